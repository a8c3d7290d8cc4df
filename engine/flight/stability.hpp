#pragma once
// Stability derivatives, linear models and modes of flapping flight about a trimmed state
// (seed 001 §2.4, eqs. 2.3-2.6; Taylor & Thomas 2003; Sun & Xiong 2005).
//
// Derivatives are central differences of the cycle-averaged loads (flight/cycle_average) in
// one state at a time: X_u = [X(u0 + du) - X(u0 - du)] / (2 du), and so on, du a fraction of
// the reference velocity U = 2 Phi f r2 (Phi the stroke amplitude, peak to peak; seed 003
// p. 165), dq the same fraction of 2 pi f. A step study repeats them at several fractions.
//
// Longitudinal model (flight-dynamics body axes, x forward, z down, q nose up; state
// [u, w, q, theta]), linearised about u0, w0, q0 = 0, theta0 (the body angle chi):
//   u' = X/m - q w - g sin(theta),  w' = Z/m + q u + g cos(theta),  q' = M/I_yy,  theta' = q
//   A = [ X_u/m  X_w/m  X_q/m - w0  -g cos(theta0) ]
//       [ Z_u/m  Z_w/m  Z_q/m + u0  -g sin(theta0) ]
//       [ M_u/I  M_w/I  M_q/I        M_theta/I     ]
//       [ 0      0      1            0             ]                      (seed 001 eq. 2.4)
// M_theta is the change of the wings' weight moment with attitude (their mean centre of mass
// is not the body's; zero in seed 001's eq. 2.4, which puts the wings at the centre of mass).
// Seed 001 prints +g in the first row: its x or theta points the other way; the eigenvalues
// are the same. B holds the derivatives of (u', w', q', theta') with respect to the kinematic
// controls (eq. 2.3). Lateral model, state [v, p, r, phi]:
//   v' = Y/m + p w0 - r u0 + g cos(theta0) phi,
//   [I_xx -I_xz; -I_xz I_zz] [p'; r'] = [L + L_phi phi; N + N_phi phi] (the wings' weight),
//   phi' = p + tan(theta0) r.
// m is the total mass, the inertias those of the body plus the cycle-mean of the wings' about
// the body's centre of mass.
//
// Non-dimensional derivatives (seed 003 p. 165): force by rho U^2 R c, moment by
// rho U^2 R c^2, velocity by U, angular velocity by f: X_u+ = X_u / (rho U R c),
// X_q+ = X_q f / (rho U^2 R c), M_u+ = M_u / (rho U R c^2), M_q+ = M_q f / (rho U^2 R c^2).
// Eigenvalues non-dimensional as lambda / f (per wingbeat).
#include "flight/cycle_average.hpp"
#include "flight/modes.hpp"

#include <vector>

namespace wb {

// order of the nine derivatives of each plane
inline constexpr const char *kLongitudinalDerivativeNames[9] = {"X_u", "X_w", "X_q", "Z_u", "Z_w",
                                                                "Z_q", "M_u", "M_w", "M_q"};
inline constexpr const char *kLateralDerivativeNames[9] = {"Y_v", "Y_p", "Y_r", "L_v", "L_p",
                                                           "L_r", "N_v", "N_p", "N_r"};
// units of the derivatives in the order above
inline constexpr const char *kLongitudinalDerivativeUnits[9] = {
    "N s/m", "N s/m", "N s/rad", "N s/m", "N s/m", "N s/rad", "N s", "N s", "N m s/rad"};
inline constexpr const char *kLateralDerivativeUnits[9] = {"N s/m", "N s/rad",   "N s/rad",
                                                           "N s",   "N m s/rad", "N m s/rad",
                                                           "N s",   "N m s/rad", "N m s/rad"};

using Derivatives9 = std::array<Real, 9>;

struct ReferenceScales {
  Real velocity_m_s = 0; // U = 2 Phi f r2
  Real wing_length_m = 0;
  Real mean_chord_m = 0;
  Real air_density_kg_m3 = 0;
  Real frequency_hz = 0;
};
ReferenceScales reference_scales(const CycleAverager &avg, const ControlValues &c);
// non-dimensional derivatives (see the header comment), same order
Derivatives9 nondimensional_longitudinal(const Derivatives9 &d, const ReferenceScales &s);
Derivatives9 nondimensional_lateral(const Derivatives9 &d, const ReferenceScales &s);

struct StabilityOptions {
  Real step_fraction = 0.02; // du / U and dq / (2 pi f)
  std::vector<Real> step_study = {0.005, 0.01, 0.02, 0.05, 0.1};
  bool lateral = true;
  std::vector<Control> controls; // columns of B
  int pole_locus_points = 16;    // factors 1 .. 2.5
  Real pole_locus_max_factor = 2.5;
};

struct StepStudyRow {
  Real fraction = 0;
  Derivatives9 longitudinal{};
  Derivatives9 lateral{};
};

// one derivative scaled from 1 to max_factor, all others nominal (seed 001 Fig. 3)
struct PoleLocus {
  std::string derivative;
  std::vector<Real> factors;
  std::vector<std::vector<std::complex<Real>>> eigenvalues; // per factor, 1/s
};

struct StabilityResult {
  ControlValues controls{};
  BodyRates reference{}; // u0, v0, w0 of the trimmed state
  Real mass_kg = 0;
  Mat3 inertia_kg_m2 = Mat3::Zero(); // flight-dynamics body axes, about the centre of mass
  ReferenceScales scales;
  Derivatives9 longitudinal{}, lateral{};
  Vec3 wing_first_moment_kg_m = Vec3::Zero(); // of the trimmed wingbeat, flight-dynamics axes
  Real M_theta_N_m_per_rad = 0;               // the wings' weight, pitch row of A (x I_yy)
  Derivatives9 longitudinal_nondim{}, lateral_nondim{};
  Eigen::Matrix4d A_longitudinal = Eigen::Matrix4d::Zero();
  Eigen::Matrix4d A_lateral = Eigen::Matrix4d::Zero();
  Eigen::MatrixXd B_longitudinal, B_lateral; // 4 x controls
  std::vector<Mode> modes_longitudinal, modes_lateral;
  std::vector<StepStudyRow> step_study;
  std::vector<PoleLocus> pole_loci; // longitudinal, one per derivative
  long long element_evaluations = 0;
  bool finite = true;
};

// derivatives at one step fraction (longitudinal and, when asked, lateral)
void derivatives_at(CycleAverager &avg, const ControlValues &c, const BodyRates &ref, Real fraction,
                    bool lateral, Derivatives9 &lon, Derivatives9 &lat);

// the 4 x 4 system matrices from the derivatives (see the header comment)
// S_kg_m: the wings' first moment of mass about the body's centre of mass (AveragedLoads); its
// weight's moment changes with attitude: M_theta = g (S_x sin theta0 - S_z cos theta0) in the
// pitch row, L_phi = -g S_z cos theta0 and N_phi = g S_x cos theta0 in the lateral one
// (flight-dynamics axes; a wing centre of mass above the body's, S_z < 0, destabilises)
Eigen::Matrix4d longitudinal_matrix(const Derivatives9 &d, Real mass_kg, Real Iyy_kg_m2,
                                    const BodyRates &ref, Real theta0_rad, Real g_m_s2,
                                    const Vec3 &S_kg_m = Vec3::Zero());
Eigen::Matrix4d lateral_matrix(const Derivatives9 &d, Real mass_kg, const Mat3 &inertia_kg_m2,
                               const BodyRates &ref, Real theta0_rad, Real g_m_s2,
                               const Vec3 &S_kg_m = Vec3::Zero());

StabilityResult analyse_stability(CycleAverager &avg, const ControlValues &trimmed,
                                  const StabilityOptions &options);

} // namespace wb
