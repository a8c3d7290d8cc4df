#pragma once
// Hover trim, stability derivatives and modes of seed 001's fruit fly from the 2D
// Navier-Stokes strip with the chordwise flexible wing (fsi/flexible_wing_flow.hpp), and the
// same for a rigid wing flying the flexible wing's hover pitch schedule (seed 001 §2.4, §3).
//
// Cycle averages (seed 001 eqs. 2.5-2.6). A trim evaluation continues the flow from a
// checkpoint, runs `settle_cycles` (controls blended in) and averages the loads over
// `average_cycles`. The derivatives use the body in a perturbed state from the trimmed
// hover, both signs from the same flow state: X_u = [X(+du) - X(-du)] / (2 du) and so on,
// du = fraction x U, dq = fraction x 2 pi f. By default they are seed 001's: "the average
// response (over a single flapping period) of a flyer in equilibrium to a perturbation"
// (§2.4), i.e. derivative_settle_cycles = 0 and derivative_average_cycles = 1: the first
// cycle after the perturbation starts, with the hover wake still in place. Because both
// signs start from one flow state, the wake's cycle-to-cycle variation (a few per cent of the
// weight between cycles) cancels in the difference. Settling cycles give the derivatives of
// a wake adapted to the perturbed state instead (docs/CFD.md "Flexible wing" compares both).
// A velocity perturbation is a wind -du with the body held (FlexibleWingFlow::set_wind:
// Galilean, and the wing stays in the box); a pitch-rate case turns the body at dq about its
// centre of mass from the trim attitude (BodyMode::kPrescribed; over one cycle it turns by
// 2 pi x rate_fraction = 0.063 rad at the default dq, over 5 cycles by 0.31 rad).
//
// Trim (seed 001 §2.1): the residuals r = (X / W, (-Z - W) / W, M / (W R)) of the cycle means
// are driven below the tolerance over (Z, beta, zeta_phi) by Newton steps with a
// forward-difference Jacobian (base and columns from one flow state over the same window),
// updated by Broyden's rank-one formula between evaluations
// (each evaluation continues the flow from the last, so the wake adapts as the controls move:
// continuation rather than a restart from rest). Steps are limited to max_step_rad per control,
// the limit halves whenever the largest residual grows, and the result is the best evaluation
// (from which the flow then continues).
//
// Free flight (seed 001 Fig. 8): from the trimmed hover the body is released (BodyMode::kFree)
// and its cycle-mean state recorded.
#include "flight/stability.hpp"
#include "fsi/flexible_wing_flow.hpp"

#include <array>
#include <complex>
#include <functional>
#include <string>
#include <vector>

namespace wb {

struct CfdHoverOptions {
  // from rest, before anything is averaged: a 2D hover wake in a 12-chord box takes about 8
  // cycles to settle (docs/CFD.md "Flexible wing")
  int startup_cycles = 8;
  int settle_cycles = 2;  // after a change of controls or body state
  int average_cycles = 3; // averaged
  bool trim = true;
  // on each residual; 3-cycle means of a 2D hover vary by about 0.06 W from one window to the
  // next (docs/CFD.md "Flexible wing")
  Real trim_tolerance = 0.08;
  int max_trim_iterations = 8;
  Real jacobian_step_rad = 1.0 * kPi / 180; // finite-difference step of each control
  Real max_step_rad = 4.0 * kPi / 180;      // Newton step limit per control
  bool derivatives = true;
  Real velocity_fraction = 0.05; // du / U (above the cycle-to-cycle variation)
  Real rate_fraction = 0.01;     // dq / (2 pi f)
  // cycles of each derivative evaluation: held in the perturbed state before averaging, and
  // averaged (seed 001 §2.4: one period, no settling)
  int derivative_settle_cycles = 0;
  int derivative_average_cycles = 1;
  // hover states the derivative cases start from: 1 is seed 001's one equilibrium; n > 1
  // repeats every case from the ends of n successive hover cycles and gives the mean, with the
  // standard error of that mean (the spread of a 2D hover wake's response from one cycle to the
  // next; successive cycles are correlated and a new start-up or trim is not covered, so it is
  // a lower bound on the uncertainty; docs/CFD.md "Flexible wing"). Costs n - 1 hover cycles
  // more besides the cases.
  int derivative_starts = 1;
  bool rigid_comparison = true; // the rigid wing with the flexible hover schedule
  bool trim_rigid = true;       // re-trim the rigid wing (same schedule)
  int free_flight_cycles = 0;   // released from hover, each wing
  int chord_snapshots = 12;     // phases of the deformed-chord figure (Fig. 6)
  // progress: stage name and fraction of the whole analysis; stop: true to abandon
  std::function<void(const std::string &stage, Real fraction)> progress;
  std::function<bool()> stop;
};

struct CfdTrimStep {
  FlapControls controls;
  Eigen::Vector3d residuals = Eigen::Vector3d::Zero();
};

struct FreeFlightCycle {
  int cycle = 0;
  BodyPlaneState body; // at the cycle's end
};

struct CfdWingAnalysis {
  bool flexible = true;
  bool done = false;
  FlapControls controls;                               // trimmed (or best) [rad]
  Eigen::Vector3d residuals = Eigen::Vector3d::Zero(); // at `controls`
  bool trimmed = false;
  std::vector<CfdTrimStep> trim_history;
  FlexibleWingCycle hover; // the hover cycle at `controls`
  std::vector<FlexibleWingSample> hover_samples;
  // chord snapshots at `chord_snapshots` phases tau = k / n of the hover cycle and of the
  // +du cycle, points relative to the centre of mass [m]
  std::vector<Real> snapshot_tau;
  std::vector<std::vector<Eigen::Vector2d>> hover_chords, perturbed_chords;
  // derivatives (flight/stability order: X_u X_w X_q Z_u Z_w Z_q M_u M_w M_q), SI
  Derivatives9 derivatives{};
  Derivatives9 derivatives_per_mass{}; // X, Z over m; M over I_yy
  // with derivative_starts n > 1: each start's derivatives (SI), and the standard error of
  // their mean, s / sqrt(n) (SI and per mass); zero with one start
  std::vector<Derivatives9> derivative_samples;
  Derivatives9 derivative_std_error{};
  Derivatives9 derivative_std_error_per_mass{};
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  std::vector<Mode> modes;
  Real max_real_part_per_s = 0;
  int unstable_oscillatory_pairs = 0;
  bool stable = false; // every eigenvalue with a negative real part
  std::vector<FreeFlightCycle> free_flight;
  Real mean_subiterations = 0;
  Real max_residual = 0;
  long long steps = 0;
};

struct CfdHoverResult {
  bool ok = false;
  std::string failure; // why not (a flow failure, stopped)
  FlexibleWingScales scales;
  CfdWingAnalysis flexible, rigid;
  Real wall_s = 0;
};

// Runs the analysis (see the header comment). Throws SimError (kInvalidInput) for a bad setup
// (FlexibleWingFlow's checks); numerical failure and stops end in ok = false with a reason.
CfdHoverResult analyse_cfd_hover(const FlexibleWingSetup &setup, const FlapControls &initial,
                                 const CfdHoverOptions &options);

// the flapping cycles the options imply (an upper bound when trimming), for estimates
long long cfd_hover_cycles(const CfdHoverOptions &options);

} // namespace wb
