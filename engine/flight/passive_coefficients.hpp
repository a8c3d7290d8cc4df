#pragma once
// Passive (open-loop) coefficients of seed 003's pitch model measured on the quasi-steady
// model, as seed 003 measured them on its robotic flapper (Figs. 9-10): cycle-averaged
// horizontal force and pitch moment of the hovering insect
//   (B) translating fore and aft at advance ratios J = V / (2 Phi n R) (V along the global
//       x axis, seed 003 p. 165), body angle held;
//   (C) pitching at constant rates from -30 to 30 deg per stroke (about the body's centre of
//       mass; the seed rotated about the wing base and added the stroke plane's translation by
//       eq. 19 -- about the centre of mass that translation is part of the motion);
//   (A) with the feathering program modulated by psi_add (seed 003 eqs. 4-6, PsiAddProgram).
// Slopes by least-squares lines through the points, in seed 003's signs (x backward):
//   X_xdot       = dF_forward / dV_backward ... = -dF_x/dV_x   passive translational damping
//   K_xdot_theta = dM_noseup / dV_x (forward)                   pitch torque per velocity
//   M_thetadot   = -dM_noseup / dq                               passive pitch damping
// all positive when they act as seed 003's terms do (-X_xdot xdot, -K_xdot_theta xdot,
// -M_thetadot thetadot with xdot backward); docs/CONTROL.md.
#include "flight/cycle_average.hpp"

#include <vector>

namespace wb {

struct PassiveSweepPoint {
  Real parameter = 0;          // J [-], pitch rate [deg/stroke] or psi_add [deg]
  Real horizontal_force_N = 0; // G x (forward), cycle mean
  Real vertical_force_N = 0;   // G z (up)
  Real pitch_moment_Nm = 0;    // nose up, about the centre of mass
};

struct PassiveCoefficients {
  std::vector<PassiveSweepPoint> advance, pitch_rate, psi_add;
  Real X_xdot_N_s_per_m = 0;         // passive translational damping
  Real K_xdot_theta_N_s = 0;         // pitch torque per (backward) velocity, seed 003 sign
  Real M_thetadot_N_m_s_per_rad = 0; // passive pitch damping
  Real pitch_moment_per_psi_add_Nm_per_rad = 0; // control effectiveness of psi_add
  Real horizontal_force_per_psi_add_N_per_rad = 0;
  Real reference_velocity_m_s = 0; // 2 Phi n R (the J scale)
  bool finite = true;
};

// least-squares slope of y over x
Real regression_slope(const std::vector<Real> &x, const std::vector<Real> &y);

PassiveCoefficients measure_passive_coefficients(CycleAverager &avg, const ControlValues &c,
                                                 const std::vector<Real> &advance_ratios,
                                                 const std::vector<Real> &pitch_rates_deg_stroke,
                                                 const std::vector<Real> &psi_add_deg);

} // namespace wb
