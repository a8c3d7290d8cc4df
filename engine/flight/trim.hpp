#pragma once
// Trim: kinematic controls for which the cycle-averaged loads balance the weight (seed 001
// §2.1 and §3.1: amplitude Z, stroke-plane angle beta and offset zeta_phi place the insect in
// hover equilibrium; seed 000 Table I gives body and stroke-plane angles for forward flight).
//
// Residuals, non-dimensional (flight/cycle_average: body frozen in the flight state, wings
// flapping), for the flight velocity of the setup (zero in hover):
//   r_1 = F_x / W,   r_2 = (F_z - W) / W,   r_3 = M / (W R)
// with F the aerodynamic force in G (x forward, z up), M the nose-up moment about the body's
// centre of mass of the air and of the wings' weight,
// W = m g the weight and R the wing length. Unknowns are any chosen subset of the controls
// within bounds; Levenberg-Marquardt (flight/least_squares) with finite-difference Jacobians
// solves the square (3 controls) or least-squares problem. Trim succeeds when every residual is
// below the tolerance; otherwise the result says which residual stayed and whether a control
// sits on its bound (no trim within the allowed ranges).
#include "flight/cycle_average.hpp"

#include <vector>

namespace wb {

struct TrimVariable {
  Control control = Control::kStrokeAmplitude;
  Real lower_rad = -kPi; // bounds of the control's value [rad]
  Real upper_rad = kPi;
};

struct TrimOptions {
  std::vector<TrimVariable> variables; // default (empty): amplitude, stroke plane, offset
  Real tolerance = 1e-6;               // on each non-dimensional residual
  int max_iterations = 60;
};

struct TrimResult {
  bool trimmed = false;
  std::string reason;                                  // why not, in words
  ControlValues controls{};                            // the trimmed (or best) controls [rad]
  ControlValues initial{};                             // where the search started [rad]
  Eigen::Vector3d residuals = Eigen::Vector3d::Zero(); // r_1, r_2, r_3 at `controls`
  AveragedLoads loads;                                 // at `controls`
  int iterations = 0;
  int evaluations = 0;        // cycle averages
  std::vector<bool> at_bound; // per variable
  std::vector<TrimVariable> variables;
  long long element_evaluations = 0;
};

// the three residuals at controls c (see the header comment)
Eigen::Vector3d trim_residuals(CycleAverager &avg, const ControlValues &c, AveragedLoads *loads);

TrimResult trim(CycleAverager &avg, const TrimOptions &options);

} // namespace wb
