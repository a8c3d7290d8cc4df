#pragma once
// Flexible-wing CFD runs of a spec (/flexible_wing, docs/API.md "Flexible wing CFD runs"):
// seed 001's 2D Navier-Stokes strip with the chordwise flexible wing strongly coupled to the
// flow (fsi/flexible_wing_flow.hpp), its hover trim over (Z, beta, zeta_phi), stability
// derivatives, A, modes, the rigid wing flying the flexible wing's hover pitch schedule, and
// free flight (flight/cfd_hover.hpp). The result has, per wing, the trimmed controls, the trim
// history, the hover cycle means, the derivatives with their units and per unit mass, A, the
// modes, the chord snapshots of seed 001 Fig. 6 in `analysis` (kind flexible_wing_cfd), flat
// summary keys prefixed by the wing (flexible_X_u_N_s_per_m, rigid_max_real_part_per_s: the
// columns of a sweep table), the primary wing's hover cycle as the time series and the rigid
// wing's as tables.rigid_hover_cycle. run_spec (study/run.hpp) dispatches here.
#include "study/run.hpp"

#include <string>
#include <vector>

namespace wb {

// the coupled step's flow sub-iterations per time step of a flexible wing, for the estimate
// (Aitken-relaxed, typically 1 to 2; a rigid wing takes one)
inline constexpr double kFlexibleWingSubiterationsPerStep = 1.1;

struct FlexibleWingEstimate {
  int cells_x = 0, cells_y = 0;
  int steps_per_cycle = 0;    // ceil(2 U / (cfl h f)), U = 2 pi f r2 Z
  double solver_bytes = 0;    // FlowSolver<2>::estimate_bytes of the grid [B]
  double bytes = 0;           // with the checkpoints (x 2) [B]
  double flexible_cycles = 0; // wingbeats of the analysis with the primary wing
  double rigid_cycles = 0;    // and with the rigid comparison wing
  double flow_steps = 0;      // time steps x sub-iterations, both wings [-]
  double cell_steps = 0;      // cells x flow steps [-]
  double seconds = 0;         // wall time on the spec's threads [s] (cfd/flow_run.hpp)
};
FlexibleWingEstimate estimate_flexible_wing(const FlexibleWingConfig &c);

// problems of a flexible-wing run above a memory limit [B] or a work limit (units of
// estimate_work, one per kCellStepsPerWork cell steps; <= 0: none), with pointers into
// /flexible_wing and the numbers that give the size
std::vector<Problem> flexible_wing_limit_problems(const FlexibleWingConfig &c,
                                                  double max_memory_bytes, double max_work);

// FlexibleWingFlow names its setup's fields ("/flexible_wing/cells_per_chord"); the spec
// groups them (/flexible_wing/grid/cells_per_chord): the spec's pointer of such a problem
std::string flexible_wing_spec_pointer(const std::string &setup_pointer);

RunResult run_flexible_wing(const RunConfig &cfg, const RunControl &control = {});

} // namespace wb
