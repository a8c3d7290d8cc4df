#pragma once
// CFD runs of a spec (/cfd, docs/API.md "CFD runs"): the 2D incompressible Navier-Stokes
// solver (engine/cfd, docs/CFD.md) around rigid bodies in prescribed motion (fixed, heave and
// pitch oscillation, a rotation pulse that starts vortex shedding early). The result has force
// coefficients per body (mean, rms and amplitude over the last whole shedding periods of the
// second half of the run, the Strouhal number from the lift's zero up-crossings), a time
// series, field files at the requested times as binary artifacts, and a decimated vorticity
// snapshot in `analysis` for the plots. run_spec (study/run.hpp) dispatches here.
#include "study/run.hpp"

#include "cfd/field_io.hpp"
#include "cfd/flow_run.hpp"

#include <vector>

namespace wb {

// A server's work limit (study/run.hpp estimate_work, wingbeat-server --max-work) counts a CFD
// run at one unit per this many cell steps (cells x time steps). A cell step costs about 60 ns
// on one core (cfd/flow_run.hpp), a blade-element evaluation about 30 ns (docs/PERFORMANCE.md):
// the default limit of 2e8 admits CFD runs of 4e9 cell steps (about four minutes on one core;
// the cylinder-re100 preset takes 2.8e9), where it admits quasi-steady runs of about six
// seconds: a CFD run is worth more time.
inline constexpr double kCellStepsPerWork = 20;
// default memory limit of a CFD run: solver and field snapshots [B] (wingbeat run
// --max-memory-mb, wingbeat-server --max-cfd-memory-mb)
inline constexpr double kDefaultMaxCfdMemoryBytes = 2048.0 * 1024 * 1024;
// the decimated vorticity snapshot of the result document has at most this many nodes
inline constexpr int kSnapshotMaxX = 256, kSnapshotMaxY = 192;

struct CfdEstimate {
  double solver_bytes = 0; // the solver's fields [B]
  double field_bytes = 0;  // the field snapshots kept for the artifacts [B]
  double steps = 0;        // time steps [-]
  double cell_steps = 0;   // cells x steps [-]
  double seconds = 0;      // wall time on the spec's threads [s]
  double bytes() const { return solver_bytes + field_bytes; }
};
CfdEstimate estimate_cfd(const CfdConfig &c);

// problems of a CFD run above a memory limit [B] or a work limit (units of estimate_work;
// <= 0: none), with pointers into /cfd and the numbers that give the size
std::vector<Problem> cfd_limit_problems(const CfdConfig &c, double max_memory_bytes,
                                        double max_work);

// the prescribed motion of a body (poses with consistent rates)
cfd::Motion2 cfd_motion(const CfdBodyConfig &b);

// bytes of one field file (cfd/field_io.hpp layout), through a temporary file
std::string field_file_bytes(const cfd::FieldFile &f);

RunResult run_cfd(const RunConfig &cfg, const RunControl &control = {});

} // namespace wb
