// Seed 003 (Cheng, Deng & Hedrick, mechanics and control of pitching manoeuvres in a freely
// flying hawkmoth) against the closed-loop pitch model (flight/pitch_control.hpp,
// docs/CONTROL.md): the '+' conversions of the seed's coefficient pairs and eq. 19, the
// eigenvalues and eigenvectors of Table 4, the open-loop instability, the derivative-only
// stability threshold of Fig. 12 and the delay tolerance of Fig. 14.
#include "validation/case_groups.hpp"

#include "flight/pitch_control.hpp"

#include <cmath>
#include <complex>

namespace wb::validation {
namespace control_detail {

const PitchMode *find_mode(const PitchEigen &e, PitchModeKind kind) {
  for (const PitchMode &m : e.modes)
    if (m.kind == kind)
      return &m;
  return nullptr;
}

double deg_of(std::complex<double> z) { return std::arg(z) * kRadToDeg; }

void conversions(std::vector<Case> &out) {
  const PitchScales s = mean_moth_scales_seed003();
  const PitchScales s28 = mean_moth_scales_seed003(28);
  struct Pair {
    const char *id, *what;
    double si, plus;
    GainKind kind;
    const char *src;
  };
  const Pair pairs[] = {
      {"Kxdot", "K_xdot+ of 7.2 mN ms/mm (closed-loop fit)", 7.2e-3, 2.5,
       GainKind::kForcePerVelocity, "seed 003 Results, Flight stabilization"},
      {"Xxdot", "X_xdot+ of 5.3 mN ms/mm (passive, Fig. 10Bii)", 5.3e-3, 1.9,
       GainKind::kForcePerVelocity, "seed 003 Results, Aerodynamic force and torque"},
      {"Kthetadot", "K_thetadot+ of 7490.4 mm mN ms/rad (closed-loop fit)", 7490.4e-9, 1.7,
       GainKind::kTorquePerAngularVelocity, "seed 003 Results, Flight stabilization"},
      {"Ktheta", "K_theta+ of 113.4 mm mN/rad (closed-loop fit)", 113.4e-6, 0.9,
       GainKind::kTorquePerAngle, "seed 003 Results, Flight stabilization"},
      {"Kxdottheta", "K_xdot^theta+ of 69.0 mN ms (passive, Fig. 10Bi)", 69.0e-6, 1.3,
       GainKind::kTorquePerVelocity, "seed 003 Results, Aerodynamic force and torque"},
      {"Mdelay", "M_thetadot+ of 1329 mm mN ms/rad (delay study)", 1329e-9, 0.3,
       GainKind::kTorquePerAngularVelocity, "seed 003 Results, Effect of sensory latencies"},
  };
  const std::string why =
      "6 %: mean moth of Table 1 (n = 29 Hz, Phi = 90 deg horizontal, R = 51.3 mm, c = 19.5 mm, "
      "r2 = 0.51) in air of 1.2 kg/m^3; the seed prints 1-2 digits (0.9 is 0.85-0.95) and its "
      "'+' values fit n = 28 Hz better (rows -28Hz); the 108 deg body-xy amplitude would give "
      "17-31 % less";
  for (const Pair &p : pairs) {
    out.push_back({std::string("003-plus-") + p.id, p.what, p.src, "-", p.plus,
                   gain_to_plus(p.si, p.kind, s), 0.06, Expect::kPass, why});
    out.push_back(
        {std::string("003-plus-") + p.id + "-28Hz", std::string(p.what) + ", scales at n = 28 Hz",
         p.src, "-", p.plus, gain_to_plus(p.si, p.kind, s28), 0.02, Expect::kInformative,
         "the frequency the seed's Table 4 ratios lambda / lambda+ imply (27.7-28.1 Hz)"});
  }
  // eq. 19 in '+' form, l1 / R = 0.27 (Table 1), with K_xdot^theta+ = 1.3 as the seed
  out.push_back({"003-eq19-plus", "M~_thetadot+ = K_xdot^theta+ l1_hat / (2 Phi r2_hat), eq. 19",
                 "seed 003 Results (0.22 from 1.3)", "-", 0.22,
                 translation_pitch_damping_plus(1.3, 0.27, 90 * kDegToRad, 0.51), 0.02,
                 Expect::kPass,
                 "2 %: the seed prints two digits; the printed eq. 19 is garbled (a sum, a body "
                 "length ratio L_hat), the product with L_hat = 1 is what gives 0.22"});
  out.push_back({"003-eq19-dim", "M~_thetadot = K_xdot^theta l1, l1 = 0.27 R (eq. 19)",
                 "seed 003 Results (983 mm mN ms/rad)", "mm mN ms/rad", 983,
                 translation_pitch_damping_N_m_s(69.0e-6, 0.27 * 51.3e-3) * 1e9, 0.05,
                 Expect::kInformative, "l1 / R = 0.27 is printed to two digits (0.278 gives 983)"});
}

void eigen_cases(std::vector<Case> &out) {
  const PitchModel m = mean_moth_seed003();
  const PitchScales s = mean_moth_scales_seed003();
  const PitchEigen e = analyse_pitch_modes(m, s);
  const PitchMode *m1 = find_mode(e, PitchModeKind::kNeutral);
  const PitchMode *m2 = find_mode(e, PitchModeKind::kSubsidence);
  const PitchMode *m3 = find_mode(e, PitchModeKind::kStableOscillation);
  const char *src = "seed 003 Table 4";
  const std::string why1 = "1 %: the table prints three digits; the coefficients are the "
                           "dimensional ones of the text (mean_moth_seed003)";
  const double nan = std::nan("");
  out.push_back({"003-T4-lambda1", "mode 1 eigenvalue |lambda_1| (structural zero of dx)", src,
                 "1/s", 1e-9, m1 ? std::abs(m1->eigenvalue_1_s) : nan, 0, Expect::kPass,
                 "the table's 0: x does not feed back (first column of eq. 20 is zero)", true});
  out.push_back({"003-T4-lambda2", "mode 2 eigenvalue lambda_2 (subsidence)", src, "1/s", -16.0,
                 m2 ? m2->eigenvalue_1_s.real() : nan, 0.01, Expect::kPass, why1});
  out.push_back({"003-T4-lambda3-re", "mode 3 eigenvalue, real part (oscillation)", src, "1/s",
                 -8.60, m3 ? m3->eigenvalue_1_s.real() : nan, 0.01, Expect::kPass, why1});
  out.push_back({"003-T4-lambda3-im", "mode 3 eigenvalue, imaginary part", src, "1/s", 14.80,
                 m3 ? m3->eigenvalue_1_s.imag() : nan, 0.01, Expect::kPass, why1});
  // invariants of eq. 20 from the model alone (no eigen-solver): trace and 3x3 determinant
  // against the sum and product of the Table 4 eigenvalues
  const Eigen::Matrix4d a = system_matrix(m);
  out.push_back({"003-T4-trace", "trace of eq. 20, K_xdot/m_b + K_thetadot/I_yy (negated)",
                 "seed 003 Table 4: -16.0 - 2 x 8.60", "1/s", -33.2, a.trace(), 0.01, Expect::kPass,
                 "1 %: sum of the printed eigenvalues"});
  out.push_back({"003-T4-det", "determinant of the 3x3 block of eq. 20",
                 "seed 003 Table 4: -16.0 (8.60^2 + 14.80^2)", "1/s^3",
                 -16.0 * (8.60 * 8.60 + 14.80 * 14.80), a.bottomRightCorner<3, 3>().determinant(),
                 0.01, Expect::kPass, "1 %: product of the printed eigenvalues"});
  // non-dimensional values and eigenvectors
  const std::string why_plus = "lambda+ = lambda / n with n = 29 Hz; the table's ratios imply "
                               "n = 27.7-28.1 Hz (at 28 Hz: -0.572, -0.306 +/- 0.529i)";
  out.push_back({"003-T4-lambda2-plus", "mode 2 lambda_2+ = lambda_2 / n", src, "-", -0.57,
                 m2 ? m2->eigenvalue_plus.real() : nan, 0.02, Expect::kInformative, why_plus});
  out.push_back({"003-T4-lambda3-plus-re", "mode 3 Re lambda_3+", src, "-", -0.31,
                 m3 ? m3->eigenvalue_plus.real() : nan, 0.02, Expect::kInformative, why_plus});
  out.push_back({"003-T4-lambda3-plus-im", "mode 3 Im lambda_3+", src, "-", 0.53,
                 m3 ? m3->eigenvalue_plus.imag() : nan, 0.02, Expect::kInformative, why_plus});
  if (m2 && m3) {
    const auto &v2 = m2->eigenvector_plus, &v3 = m3->eigenvector_plus;
    const std::string why_v = "dtheta_b+ = 1; dx+ = dx/c, dx'+ = dx'/U, dtheta'+ = dtheta'/n "
                              "(n = 29 Hz; the speeds and rates scale with the n used)";
    out.push_back({"003-T4-xi2-xdot", "mode 2 |dx'+|", src, "-", 0.39, std::abs(v2[1]), 0.05,
                   Expect::kInformative, why_v});
    out.push_back({"003-T4-xi2-thetadot", "mode 2 |dtheta_b'+|", src, "-", 0.57, std::abs(v2[3]),
                   0.05, Expect::kInformative, why_v});
    out.push_back({"003-T4-xi2-x", "mode 2 |dx+|", src, "-", 3.2, std::abs(v2[0]), 0.05,
                   Expect::kInformative,
                   "dx+ = (dx'/lambda)/c; the table's dx+ of both modes sits 11-13 % above "
                   "dx'/(lambda c) from its own dx'+ and lambda (a different length scale?)"});
    out.push_back({"003-T4-xi3-xdot", "mode 3 |dx'+|", src, "-", 0.28, std::abs(v3[1]), 0.05,
                   Expect::kInformative, why_v});
    out.push_back({"003-T4-xi3-xdot-phase", "mode 3 phase of dx'+", src, "deg", -103, deg_of(v3[1]),
                   0.01, Expect::kInformative, "phases are independent of n"});
    out.push_back({"003-T4-xi3-thetadot", "mode 3 |dtheta_b'+|", src, "-", 0.61, std::abs(v3[3]),
                   0.05, Expect::kInformative, why_v});
    out.push_back({"003-T4-xi3-thetadot-phase", "mode 3 phase of dtheta_b'+", src, "deg", 120,
                   deg_of(v3[3]), 0.01, Expect::kInformative, "phases are independent of n"});
    out.push_back({"003-T4-xi3-x", "mode 3 |dx+|", src, "-", 2.18, std::abs(v3[0]), 0.05,
                   Expect::kInformative, "see 003-T4-xi2-x"});
  }
}

void open_loop(std::vector<Case> &out) {
  const PitchScales s = mean_moth_scales_seed003();
  const PitchEigen e = analyse_pitch_modes(mean_moth_seed003().open_loop(), s);
  const PitchMode *osc = find_mode(e, PitchModeKind::kUnstableOscillation);
  const PitchMode *sub = find_mode(e, PitchModeKind::kSubsidence);
  const char *src = "seed 003 Results, Flight stabilization (passive dynamics)";
  out.push_back({"003-open-mode3-unstable",
                 "open loop (K_xdot^a = K_thetadot^a = K_theta = 0): mode 3 is an unstable "
                 "oscillation (1 = yes)",
                 src, "-", 1, osc ? 1.0 : 0.0, 0.01, Expect::kPass,
                 "passive coefficients X_xdot, M~_thetadot, K_xdot^theta"});
  out.push_back({"003-open-mode2-stable", "open loop: mode 2 is still a subsidence (1 = yes)", src,
                 "-", 1, sub ? 1.0 : 0.0, 0.01, Expect::kPass, ""});
  if (osc) {
    const double lag = std::arg(osc->eigenvalue_1_s) * kRadToDeg; // phase of dtheta' on dtheta
    out.push_back({"003-open-mode3-phase", "open loop mode 3: phase of dtheta_b' ahead of dtheta_b",
                   std::string(src) + " (smaller than 90 deg)", "deg", 90, lag, 0, Expect::kPass,
                   "an upper bound in the seed", true});
  }
}

void thresholds(std::vector<Case> &out) {
  const PitchModel m = mean_moth_seed003();
  const PitchScales s = mean_moth_scales_seed003();
  const char *src = "seed 003 Results, Fig. 12B (K_thetadot+ > 1.5 without K_theta)";
  out.push_back({"003-Fig12-Dthreshold",
                 "smallest K_thetadot+ that stabilises eq. 20 with K_theta = 0", src, "-", 1.5,
                 min_stabilising_K_thetadot_plus(m, s), 0, Expect::kPass,
                 "the seed gives a sufficient value read off a contour plot; measured 1.16 "
                 "(Routh-Hurwitz: (a + b) a b > g K_xdot^theta / I_yy, a = K_xdot/m_b)",
                 true});
  PitchModel passive_x = m;
  passive_x.K_xdot_a_N_s_m = 0;
  out.push_back({"003-Fig12-Dthreshold-passiveX",
                 "the same threshold with K_xdot = X_xdot (no active x' feedback)", src, "-", 1.5,
                 min_stabilising_K_thetadot_plus(passive_x, s), 0.1, Expect::kInformative,
                 "1.41 at 29 Hz, 1.46 at 28 Hz: Fig. 12 may hold K_xdot at its passive value"});
  out.push_back({"003-Fig12-Pbest",
                 "K_theta+ of the largest stability margin at the fitted "
                 "K_thetadot+ (min over K_theta+ of max Re lambda)",
                 "seed 003 Results, Fig. 12B (about 2.5)", "-", 2.5, most_stable_K_theta_plus(m, s),
                 0.1, Expect::kInformative,
                 "not reproduced: Re lambda_3 falls monotonically with K_theta+ (to 10) at every "
                 "K_thetadot+ from 0.5 to 4; the overall margin peaks where mode 2 takes over, at "
                 "K_theta+ = 1.2-2.3 depending on K_thetadot+"});
}

void delays(std::vector<Case> &out) {
  const PitchScales s = mean_moth_scales_seed003();
  const DelayGainSet large = seed003_delay_gain_sets()[2];
  const PitchModel m = delay_study_model(large, s);
  const DelayMap map = delay_map(m);
  const DelayTolerance tol = delay_tolerance(map);
  const char *src = "seed 003 Discussion, Fig. 14C (2.7 and 0.65 wingbeats)";
  const std::string setup = "gain set (4.9, 3.7, 1.6) fitted at (2, 0.5) wingbeats, "
                            "M_thetadot+ = 0.3, 20 deg initial pitch offset, 70 wingbeats, "
                            "unstable past 90 deg";
  // the grid (31 x 31 over [0, 3] x [0, 1]) locates the change, bisection refines it
  const double crit_d = critical_delay_wingbeats(m, false, 0, tol.tau_thetadot_wingbeats,
                                                 tol.tau_thetadot_wingbeats + 1.0 / 30);
  const double crit_t = tol.tau_theta_wingbeats < 3
                            ? critical_delay_wingbeats(m, true, 0, tol.tau_theta_wingbeats,
                                                       tol.tau_theta_wingbeats + 0.1)
                            : critical_delay_wingbeats(m, true, 0, tol.tau_theta_wingbeats, 6);
  out.push_back({"003-Fig14C-tau-thetadot",
                 "largest derivative delay tau_thetadot still stable (tau_theta = 0)", src,
                 "wingbeats", 0.65, crit_d, 0.1, Expect::kInformative,
                 setup + "; 3.7 read as K_thetadot^a+ (with 3.7 the total: 0.71)"});
  out.push_back({"003-Fig14C-tau-theta",
                 "largest proportional delay tau_theta still stable (tau_thetadot = 0)", src,
                 "wingbeats", 2.7, crit_t, 0.1, Expect::kInformative,
                 setup + "; stable over the whole 0-3 wingbeat axis of Fig. 14 (with 3.7 the "
                         "total: 2.80)"});
}

} // namespace control_detail

void control_cases(std::vector<Case> &out) {
  control_detail::conversions(out);
  control_detail::eigen_cases(out);
  control_detail::open_loop(out);
  control_detail::thresholds(out);
  control_detail::delays(out);
}

} // namespace wb::validation
