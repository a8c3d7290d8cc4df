#pragma once
// Closed-loop pitch control of a hovering hawkmoth: seed 003 (mechanics and control of pitching
// manoeuvres in a freely flying hawkmoth), eqs. 13-23, Tables 3-4, Figs. 12 and 14. See
// docs/CONTROL.md.
//
// Fore/aft translation x (positive backward) and body pitch theta_b about hover (theta_b^h),
// the lift held equal to the weight and fixed in the body frame (seed 003 eqs. 13-14):
//   m_b x''        = X + m_b g sin(theta_b - theta_b^h)                            (13)
//   I_yy theta_b'' = M                                                             (14)
//   X = -(X_xdot + K_xdot^a) x' = -K_xdot x'                                       (15)
//   M = -(M_thetadot + K_thetadot^a) theta_b' - K_theta (theta_b - theta_b^h) - K_xdot^theta x'
//     = -K_thetadot theta_b' - K_theta (theta_b - theta_b^h) - K_xdot^theta x'     (16)
// X_xdot and M_thetadot are entered here as positive damping magnitudes (the seed's stability
// derivatives are their negatives: eq. 15 as printed, X = X_xdot x' - K^a x'); K_xdot^theta is
// the pitch-down torque per backward velocity (passive, seed 003 Fig. 10B: 69.0 mN ms).
// Eq. 18 as printed ends in "- K_xdot^theta / I_yy x"; eqs. 16, 20 and 22 have x', which is
// what the coefficient's unit (torque per velocity) demands, and what is used here.
// Eqs. 17-18 divide (13)-(16) by m_b and I_yy. Linearised about hover (eq. 20), on
// [dx, dx', dtheta, dtheta']:
//   A = [ 0  1              0              0
//         0  -K_xdot/m_b    g              0
//         0  0              0              1
//         0  -K_xdot^theta/I_yy  -K_theta/I_yy  -K_thetadot/I_yy ].
// With sensory delays (eqs. 21-22) the active terms see the past:
//   x''(t)     = -K_xdot/m_b x'(t) + g sin(theta(t - tau_theta) - theta_h)          (21)
//   theta''(t) = -K_thetadot^a/I theta'(t - tau_thetadot) - M_thetadot/I theta'(t)
//                - K_theta/I (theta(t - tau_theta) - theta_h) - K_xdot^theta/I x'(t) (22)
// (eq. 21 as printed delays the gravity term too; DelayedSimOptions::delay_gravity = false
// gives the physical reading with the current attitude). Eq. 23: the RMS of theta - theta_h
// over T = 70 wingbeats; unstable when |theta_b| exceeds 90 deg (Fig. 14).
//
// Non-dimensional '+' values (seed 003 Methods): length by the mean chord c, time by 1/n,
// velocity by U = 2 Phi n R r2_hat, force by rho U^2 R c, torque by rho U^2 R c^2.
#include "core/types.hpp"
#include "flight/least_squares.hpp"
#include "flight/modes.hpp"

#include <array>
#include <complex>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace wb {

inline constexpr Real kPitchNaN = std::numeric_limits<Real>::quiet_NaN();

// ---- reference scales and '+' conversions ------------------------------------------------

struct PitchScales {
  Real chord_m = 0;              // mean chord c [m]
  Real wing_length_m = 0;        // R [m]
  Real frequency_hz = 0;         // n [Hz]
  Real stroke_amplitude_rad = 0; // Phi [rad]
  Real r2_hat = 0;               // radius of the second moment of area / R [-]
  Real fluid_density_kg_m3 = 0;  // rho [kg/m^3]

  Real length_m() const { return chord_m; }
  Real time_s() const { return 1 / frequency_hz; }
  Real velocity_m_s() const { // U = 2 Phi n R r2_hat
    return 2 * stroke_amplitude_rad * frequency_hz * wing_length_m * r2_hat;
  }
  Real force_N() const { // rho U^2 R c
    return fluid_density_kg_m3 * velocity_m_s() * velocity_m_s() * wing_length_m * chord_m;
  }
  Real torque_N_m() const { return force_N() * chord_m; } // rho U^2 R c^2
};

// Mean moth of seed 003 Table 1: c = 19.5 mm, R = 51.3 mm, n = 29 Hz, Phi = 90 deg (the
// horizontal stroke amplitude: the body-xy 108 deg gives + values 17-31 % too small),
// r2_hat = 0.51, rho = 1.2 kg/m^3 (docs/CONTROL.md: the residual mismatch of the seed's pairs).
PitchScales mean_moth_scales_seed003(Real frequency_hz = 29);

enum class GainKind {
  kForcePerVelocity,         // K_xdot, X_xdot [N s/m]:    K+ = K U / (rho U^2 R c)
  kTorquePerAngularVelocity, // K_thetadot, M [N m s/rad]: K+ = K n / (rho U^2 R c^2)
  kTorquePerAngle,           // K_theta [N m/rad]:         K+ = K / (rho U^2 R c^2)
  kTorquePerVelocity,        // K_xdot^theta [N s]:        K+ = K U / (rho U^2 R c^2)
};
Real gain_unit(GainKind kind, const PitchScales &s); // the SI value of K+ = 1
Real gain_to_plus(Real gain_si, GainKind kind, const PitchScales &s);
Real gain_from_plus(Real gain_plus, GainKind kind, const PitchScales &s);

// Seed 003 eq. 19: the pitch damping from the translation of the stroke plane when the body
// pitches about its centre of mass, the wing base l1 from it: M~_thetadot = K_xdot^theta l1
// [N m s/rad]; in '+' form M~+ = K_xdot^theta+ l1_hat / (2 Phi r2_hat), l1_hat = l1 / R (the
// printed eq. 19 reads as a sum and with a body-length ratio L_hat; the product with L_hat = 1
// gives the seed's 0.22 from 1.3, docs/CONTROL.md).
Real translation_pitch_damping_N_m_s(Real K_xdot_theta_N_s, Real l1_m);
Real translation_pitch_damping_plus(Real K_xdot_theta_plus, Real l1_over_R, Real Phi_rad,
                                    Real r2_hat);

// ---- the model ------------------------------------------------------------------------

struct PitchModel {
  Real m_b_kg = 0;    // body mass m_b
  Real Iyy_kg_m2 = 0; // pitch moment of inertia about the centre of mass
  Real g_m_s2 = kGravity_m_s2;
  Real theta_h_rad = 0; // hover pitch angle theta_b^h
  Real n_hz = 0;        // wingbeat frequency: the time unit of delays and durations
  // passive (open-loop) coefficients, seed 003 Fig. 10 and eq. 19
  Real X_xdot_N_s_m = 0;     // passive translational damping magnitude (flapping counter-force)
  Real K_xdot_theta_N_s = 0; // pitch torque per (backward) velocity K_xdot^theta
  Real M_thetadot_N_m_s = 0; // passive pitch damping magnitude [N m s/rad]
  // active feedback gains (superscript a), seed 003 eqs. 15-16
  Real K_xdot_a_N_s_m = 0;     // derivative feedback of x'
  Real K_thetadot_a_N_m_s = 0; // derivative feedback of theta' [N m s/rad]
  Real K_theta_N_m = 0;        // proportional feedback of theta - theta_h [N m/rad]

  Real K_xdot() const { return X_xdot_N_s_m + K_xdot_a_N_s_m; }             // eq. 15
  Real K_thetadot() const { return M_thetadot_N_m_s + K_thetadot_a_N_m_s; } // eq. 16
  PitchModel open_loop() const; // the same moth with every active gain zero
};

// The mean moth of seed 003 with the closed-loop no-delay fit of the mean kinematics (Results,
// "Flight stabilization"): K_xdot = 7.2 mN ms/mm, K_thetadot = 7490.4 mm mN ms/rad, K_theta =
// 113.4 mm mN/rad (totals), K_xdot^theta = 69.0 mN ms, X_xdot = 5.3 mN ms/mm, M_thetadot =
// M~_thetadot = 983 mm mN ms/rad (eq. 19, the seed's only estimate of the passive part for the
// no-delay analysis). The active parts are the totals minus the passives: K_xdot^a = 1.9e-3
// N s/m, K_thetadot^a = 6.5074e-6 N m s/rad. m_b = 1.42 g, I_yy = 266.7 g mm^2, n = 29 Hz,
// theta_h = 35 deg.
PitchModel mean_moth_seed003();

// Throws SimError (kInvalidInput) with a pointer-ish name for a non-physical model (mass,
// inertia or frequency not positive, a coefficient not finite).
void validate(const PitchModel &m);

// ---- linear analysis (eq. 20) --------------------------------------------------------------

Eigen::Matrix4d system_matrix(const PitchModel &m); // seed 003 eq. 20 [1/s, m/s^2 per rad, ...]

// neutral (lambda = 0: the structural zero of dx, x is not controlled), subsidence,
// divergence, stable or unstable oscillation: the classification of flight/modes
using PitchModeKind = ModeKind;
const char *pitch_mode_kind_name(PitchModeKind k);

struct PitchMode {
  PitchModeKind kind = PitchModeKind::kNeutral;
  bool conjugate_pair = false;
  std::complex<Real> eigenvalue_1_s;  // lambda [1/s]; the member with Im >= 0 of a pair
  std::complex<Real> eigenvalue_plus; // lambda / n (Table 4)
  Eigen::Vector4cd eigenvector;       // [dx, dx', dtheta, dtheta'], largest component = 1
  Eigen::Vector4cd eigenvector_plus;  // [dx/c, dx'/U, dtheta, dtheta'/n], dtheta+ = 1 (Table 4;
                                      // the largest = 1 when dtheta vanishes, as mode 1)
  Real time_to_half_s = kPitchNaN;    // ln 2 / |Re lambda| of a decaying mode
  Real time_to_half_wingbeats = kPitchNaN;
  Real time_to_double_s = kPitchNaN; // ln 2 / Re lambda of a growing mode
  Real time_to_double_wingbeats = kPitchNaN;
  Real period_s = kPitchNaN; // 2 pi / Im lambda of an oscillation
  Real period_wingbeats = kPitchNaN;
};

struct PitchEigen {
  // sorted by descending real part (the least stable first), a conjugate pair adjacent with
  // the positive imaginary part first; columns of `eigenvectors` in the same order
  std::array<std::complex<Real>, 4> eigenvalues_1_s;
  Eigen::Matrix4cd eigenvectors;
  std::vector<PitchMode> modes; // one per real eigenvalue or conjugate pair, same order
  Real max_real_1_s = 0;        // largest real part without the structural zero of dx
  bool stable = false;          // max_real_1_s < 0
};

// Eigenvalues and eigenvectors of eq. 20 (Eigen::EigenSolver); the '+' forms use scales for
// c and U and the model's n.
PitchEigen analyse_pitch_modes(const PitchModel &m, const PitchScales &s);

// Largest real part of the eigenvalues without the structural zero: eq. 20 is block
// triangular (its first column is zero), so these are the eigenvalues of the lower-right 3x3
// block on [dx', dtheta, dtheta'] [1/s].
Real max_real_part_1_s(const PitchModel &m);

// Grid over (K_theta+, K_thetadot+) (seed 003 Fig. 12): K_thetadot+ is the total (passive +
// active) derivative gain; the other coefficients are the model's.
struct StabilityMap {
  std::vector<Real> K_theta_plus;    // rows
  std::vector<Real> K_thetadot_plus; // columns
  std::vector<Real> max_real_1_s;    // row-major: [i * cols() + j] at (K_theta_plus[i],
                                     // K_thetadot_plus[j]), without the structural zero
  std::vector<Real> max_real_plus;   // the same divided by n
  int rows() const { return static_cast<int>(K_theta_plus.size()); }
  int cols() const { return static_cast<int>(K_thetadot_plus.size()); }
  Real at(int i, int j) const { return max_real_1_s[static_cast<std::size_t>(i * cols() + j)]; }
};
StabilityMap stability_map(const PitchModel &m, const PitchScales &s,
                           std::span<const Real> K_theta_plus,
                           std::span<const Real> K_thetadot_plus);

// The smallest total K_thetadot+ that makes eq. 20 stable with K_theta = 0 (bisection on the
// eigenvalues to 1e-10; NaN when not stable below max_plus).
Real min_stabilising_K_thetadot_plus(const PitchModel &m, const PitchScales &s, Real max_plus = 50);

// The K_theta+ in [0, max_plus] that minimises the largest real part (the "maximum stability"
// of seed 003 Fig. 12B) at the model's K_thetadot (scan and golden-section refinement).
Real most_stable_K_theta_plus(const PitchModel &m, const PitchScales &s, Real max_plus = 10);

// ---- delayed response (eqs. 21-23) ---------------------------------------------------------

// The initial offsets from hover; the history before t = 0 is this constant state (the moth
// rests at the offset pitch: theta' = 0 is consistent with a constant theta). Default: a
// 20 deg pitch-up offset, about the excursion of the seed's manoeuvres (Fig. 5A: the moths
// pitch up by a few tens of degrees and over-pitch to about 15 deg below hover).
struct PitchDisturbance {
  Real x_m = 0;
  Real xdot_m_s = 0;
  Real dtheta_rad = 20 * kDegToRad; // theta_b(0) - theta_h
  Real thetadot_rad_s = 0;
};

struct DelayedSimOptions {
  Real duration_wingbeats = 70;             // T of eq. 23
  int steps_per_wingbeat = 30;              // h = 1 / (n steps); delays in (0, h) are refused
  Real unstable_pitch_rad = 90 * kDegToRad; // |theta_b| above it: unstable, stop (Fig. 14)
  bool delay_gravity = true;                // eq. 21 as printed: gravity sees theta(t - tau)
  bool record = true;                       // keep the time series
};

struct DelayedResponse {
  bool ok = false; // false: invalid input or a non-finite state (reason)
  std::string reason;
  std::vector<Real> t_s, x_m, xdot_m_s, theta_rad, thetadot_rad_s; // nodes (when recorded)
  Real rms_pitch_rad = kPitchNaN;   // eq. 23 (trapezoidal rule on the nodes) up to the end or stop
  bool unstable = false;            // |theta_b| exceeded unstable_pitch_rad
  Real unstable_time_s = kPitchNaN; // first crossing (linear between nodes)
  Real unstable_time_wingbeats = kPitchNaN;
  Real end_time_s = 0;
  Eigen::Vector4d final_state = Eigen::Vector4d::Zero(); // [x, x', theta_b, theta_b'] at the end
};

DelayedResponse simulate_delayed(const PitchModel &m, Real tau_theta_wingbeats,
                                 Real tau_thetadot_wingbeats, const PitchDisturbance &d = {},
                                 const DelayedSimOptions &o = {});

// RMS and stability over a grid of delays (seed 003 Fig. 14).
struct DelayMapOptions {
  int n_tau_theta = 31;
  Real tau_theta_max_wingbeats = 3;
  int n_tau_thetadot = 31;
  Real tau_thetadot_max_wingbeats = 1;
  PitchDisturbance disturbance;
  DelayedSimOptions sim; // record is ignored (off); steps_per_wingbeat is raised, if needed, to
                         // 1 / (the smallest positive delay)
};
struct DelayMap {
  std::vector<Real> tau_theta_wingbeats;    // rows
  std::vector<Real> tau_thetadot_wingbeats; // columns
  std::vector<Real> rms_rad;                // row-major [i * cols() + j]
  std::vector<unsigned char> unstable;      // 1 where |theta_b| passed 90 deg
  int steps_per_wingbeat = 0;
  bool ok = false;
  std::string reason;
  int rows() const { return static_cast<int>(tau_theta_wingbeats.size()); }
  int cols() const { return static_cast<int>(tau_thetadot_wingbeats.size()); }
  Real rms(int i, int j) const { return rms_rad[static_cast<std::size_t>(i * cols() + j)]; }
  bool is_unstable(int i, int j) const {
    return unstable[static_cast<std::size_t>(i * cols() + j)] != 0;
  }
};
DelayMap delay_map(const PitchModel &m, const DelayMapOptions &o = {});

// Along each axis of the map with the other delay 0: the largest grid delay up to which every
// cell is stable (NaN when the no-delay cell is unstable).
struct DelayTolerance {
  Real tau_theta_wingbeats = kPitchNaN;
  Real tau_thetadot_wingbeats = kPitchNaN;
};
DelayTolerance delay_tolerance(const DelayMap &map);

// The delay (of theta when `theta_axis`, else of theta') at which the response turns unstable,
// bisected between a stable lo and an unstable hi to tolerance_wingbeats, the other delay
// fixed. NaN when lo is unstable or hi is stable.
Real critical_delay_wingbeats(const PitchModel &m, bool theta_axis, Real other_delay_wingbeats,
                              Real lo_wingbeats, Real hi_wingbeats, const PitchDisturbance &d = {},
                              const DelayedSimOptions &o = {}, Real tolerance_wingbeats = 1e-3);

// The three gain sets of the seed's delay study (Figs. 11, 13, 14), fitted with delays
// (tau_theta, tau_thetadot) = (0, 0), (1, 0.25), (2, 0.5) wingbeats; '+' values.
struct DelayGainSet {
  Real tau_theta_wingbeats = 0;
  Real tau_thetadot_wingbeats = 0;
  Real K_xdot_plus = 0;
  Real K_thetadot_plus = 0;
  bool K_thetadot_plus_is_active = false; // K_thetadot^a+ (else the total)
  Real K_theta_plus = 0;
};
// (0, 0): (2.5, 1.7, 0.9), 1.7 the total of the eq. 18 fit (text); (1, 0.25): (4.3, 2.2, 1.0)
// and (2, 0.5): (4.9, 3.7, 1.6), K_thetadot^a+ of the eq. 22 fits (Fig. 13B, 14).
std::array<DelayGainSet, 3> seed003_delay_gain_sets();
// The mean moth with the delay study's passive pitch damping M_thetadot+ = 0.3 (1329 mm mN ms
// /rad) and a gain set converted with the scales.
PitchModel delay_study_model(const DelayGainSet &g, const PitchScales &s);

// ---- fitting the gains to a measured trajectory --------------------------------------------

// A measured trajectory: t [s] (strictly increasing), x [m] (body position, positive
// backward) and theta [rad] (the absolute body pitch angle theta_b).
struct PitchTrajectory {
  std::vector<Real> t_s, x_m, theta_rad;
  std::size_t size() const { return t_s.size(); }
};

// CSV with the header line `t_s,x_m,theta_rad` (these names, this order; SI units), one
// sample per line; blank lines and lines starting with '#' are skipped; fields may carry
// spaces. A bad value is reported with its line and column (1-based, column = field number).
struct TrajectoryParse {
  bool ok = false;
  PitchTrajectory data;
  std::string error;
  int line = 0;
  int column = 0;
};
TrajectoryParse parse_trajectory_csv(std::string_view text);

// The model's x and theta_b at the sample times t (from t[0], constant history before it),
// simulated from the absolute initial state y0 = [x, x', theta_b, theta_b'] with RK4 at
// steps_per_wingbeat (no stop at 90 deg). False and the reason for invalid input.
bool simulate_samples(const PitchModel &m, Real tau_theta_wingbeats, Real tau_thetadot_wingbeats,
                      const Eigen::Vector4d &y0, std::span<const Real> t_s, int steps_per_wingbeat,
                      std::vector<Real> &x_m, std::vector<Real> &theta_rad,
                      std::string *reason = nullptr);

struct GainFitOptions {
  Real tau_theta_wingbeats = 0; // fixed delays of eqs. 21-22
  Real tau_thetadot_wingbeats = 0;
  int steps_per_wingbeat = 40;
  // the initial state [x, x', theta_b, theta_b']: given and fixed, or estimated (x, theta from
  // the first sample, the rates from a quadratic through the first 5 samples) and, when
  // fit_initial_state, refined as four nuisance parameters (the first sample is as noisy as
  // the rest)
  bool use_initial_state = false;
  Eigen::Vector4d initial_state = Eigen::Vector4d::Zero();
  bool fit_initial_state = true;
  // residual scales: the ranges of x and theta (seed 003, default) or, when positive, the
  // measurement noise of each (weighted least squares: the intervals then stay calibrated
  // when the two noise-to-range ratios differ, which nlinfit's equal-variance s^2 assumes away)
  Real sigma_x_m = 0;
  Real sigma_theta_rad = 0;
  LmOptions lm;
};

struct GainFit {
  bool ok = false; // the fit converged
  std::string reason;
  PitchModel model; // the start model with the fitted gains
  // [K_xdot total N s/m, K_thetadot^a N m s/rad, K_theta N m/rad] and their 95 % half widths
  Eigen::Vector3d gains = Eigen::Vector3d::Zero();
  Eigen::Vector3d ci95_half_width = Eigen::Vector3d::Constant(kPitchNaN);
  Eigen::Vector4d initial_state = Eigen::Vector4d::Zero();
  Real rms_x_m = kPitchNaN; // RMS output errors at the optimum
  Real rms_theta_rad = kPitchNaN;
  LmResult lm; // in scaled parameters (each divided by its start value)
};

// Output-error fit (seed 003 Table 3 with nlinfit / nlparci): minimises
//   sum_i ((x_sim(t_i) - x_i) / s_x)^2 + ((theta_sim(t_i) - theta_i) / s_theta)^2,
// s = range(x), range(theta) (or the given noise levels, see the options)
// over K_xdot (total), K_thetadot^a and K_theta (and the initial state, see the options), the
// passive coefficients and the delays held; the start model gives the first guesses (zero
// gains start at the mean moth's values).
GainFit fit_pitch_gains(const PitchModel &start, const PitchTrajectory &data,
                        const GainFitOptions &o = {});

} // namespace wb
