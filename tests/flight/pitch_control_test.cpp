// Closed-loop pitch control of seed 003 (engine/flight/pitch_control.hpp): the '+' scales, the
// system matrix and its modes against closed forms (characteristic polynomial, Routh-Hurwitz,
// the linear solution), the delayed response against an independent fine-step integration of
// eqs. 21-22, the delay map, the CSV parser and the gain fit with its confidence intervals.
#include "flight/pitch_control.hpp"

#include "core/error.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <random>

namespace wb {
namespace pitch_test {

// ---- scales ------------------------------------------------------------------------------

TEST(PitchScales, ReferenceValuesFollowTheSeedDefinitions) {
  const PitchScales s = mean_moth_scales_seed003();
  const double U = 2 * (kPi / 2) * 29 * 0.0513 * 0.51; // 2 Phi n R r2_hat
  EXPECT_NEAR(s.velocity_m_s(), U, 1e-12);
  EXPECT_NEAR(s.force_N(), 1.2 * U * U * 0.0513 * 0.0195, 1e-15);
  EXPECT_NEAR(s.torque_N_m(), 1.2 * U * U * 0.0513 * 0.0195 * 0.0195, 1e-17);
  EXPECT_NEAR(s.time_s(), 1.0 / 29, 1e-15);
  // K+ for each kind of gain, by hand
  const double F = s.force_N(), T = s.torque_N_m();
  EXPECT_NEAR(gain_to_plus(7.2e-3, GainKind::kForcePerVelocity, s), 7.2e-3 * U / F, 1e-12);
  EXPECT_NEAR(gain_to_plus(7.4904e-6, GainKind::kTorquePerAngularVelocity, s), 7.4904e-6 * 29 / T,
              1e-12);
  EXPECT_NEAR(gain_to_plus(1.134e-4, GainKind::kTorquePerAngle, s), 1.134e-4 / T, 1e-12);
  EXPECT_NEAR(gain_to_plus(6.9e-5, GainKind::kTorquePerVelocity, s), 6.9e-5 * U / T, 1e-12);
  for (GainKind k : {GainKind::kForcePerVelocity, GainKind::kTorquePerAngularVelocity,
                     GainKind::kTorquePerAngle, GainKind::kTorquePerVelocity})
    EXPECT_NEAR(gain_from_plus(gain_to_plus(3.3e-5, k, s), k, s), 3.3e-5, 1e-18);
  // a frequency change: velocity ~ n, torque ~ n^2, so K_theta+ ~ 1/n^2 and K_thetadot+ ~ 1/n
  const PitchScales s28 = mean_moth_scales_seed003(28);
  EXPECT_NEAR(gain_to_plus(1.0, GainKind::kTorquePerAngle, s28) /
                  gain_to_plus(1.0, GainKind::kTorquePerAngle, s),
              (29.0 / 28) * (29.0 / 28), 1e-12);
  EXPECT_NEAR(gain_to_plus(1.0, GainKind::kTorquePerAngularVelocity, s28) /
                  gain_to_plus(1.0, GainKind::kTorquePerAngularVelocity, s),
              29.0 / 28, 1e-12);
}

TEST(PitchScales, Eq19DimensionalAndPlusFormsAgree) {
  // M~ = K_xdot^theta l1; in '+' form K+ l1_hat / (2 Phi r2_hat): both must describe one torque
  const PitchScales s = mean_moth_scales_seed003();
  const double l1 = 0.27 * s.wing_length_m;
  const double dim = translation_pitch_damping_N_m_s(69e-6, l1);
  const double plus = translation_pitch_damping_plus(
      gain_to_plus(69e-6, GainKind::kTorquePerVelocity, s), 0.27, s.stroke_amplitude_rad, s.r2_hat);
  EXPECT_NEAR(gain_to_plus(dim, GainKind::kTorquePerAngularVelocity, s), plus, 1e-12);
}

// ---- model and linear analysis ------------------------------------------------------------

TEST(PitchModel, MeanMothTotalsArePassivePlusActive) {
  const PitchModel m = mean_moth_seed003();
  EXPECT_NEAR(m.K_xdot(), 7.2e-3, 1e-15);
  EXPECT_NEAR(m.K_thetadot(), 7490.4e-9, 1e-18);
  EXPECT_NEAR(m.K_xdot_a_N_s_m, 1.9e-3, 1e-15);
  const PitchModel ol = m.open_loop();
  EXPECT_EQ(ol.K_theta_N_m, 0);
  EXPECT_EQ(ol.K_xdot(), m.X_xdot_N_s_m);
  EXPECT_EQ(ol.K_thetadot(), m.M_thetadot_N_m_s);
}

TEST(PitchModel, SystemMatrixIsEq20) {
  const PitchModel m = mean_moth_seed003();
  const Eigen::Matrix4d a = system_matrix(m);
  // the hand check of the brief: K_xdot/m = 5.07, K_thetadot/I = 28.1, K_theta/I = 425,
  // K_xdot^theta/I = 258.7 1/s...
  EXPECT_NEAR(-a(1, 1), 5.07, 0.01);
  EXPECT_NEAR(-a(3, 3), 28.09, 0.01);
  EXPECT_NEAR(-a(3, 2), 425.2, 0.1);
  EXPECT_NEAR(-a(3, 1), 258.7, 0.1);
  EXPECT_EQ(a(1, 2), m.g_m_s2);
  EXPECT_EQ(a(0, 1), 1);
  EXPECT_EQ(a(2, 3), 1);
  EXPECT_EQ(a.col(0).norm(), 0); // x does not feed back: the structural zero
  EXPECT_NEAR(a.trace(), -33.16, 0.01);
  EXPECT_NEAR((a.bottomRightCorner<3, 3>().determinant()), -4693, 1);
}

// lambda^3 + c2 lambda^2 + c1 lambda + c0 of the 3x3 block (eq. 20 without dx)
std::complex<double> block_polynomial(const PitchModel &m, std::complex<double> l) {
  const double a = m.K_xdot() / m.m_b_kg, b = m.K_thetadot() / m.Iyy_kg_m2;
  const double k = m.K_theta_N_m / m.Iyy_kg_m2, d = m.K_xdot_theta_N_s / m.Iyy_kg_m2;
  return l * l * l + (a + b) * l * l + (a * b + k) * l + (a * k + m.g_m_s2 * d);
}

TEST(PitchModes, EigenpairsSolveTheCharacteristicEquation) {
  const PitchModel m = mean_moth_seed003();
  const PitchScales s = mean_moth_scales_seed003();
  const PitchEigen e = analyse_pitch_modes(m, s);
  const Eigen::Matrix4cd a = system_matrix(m).cast<std::complex<double>>();
  for (int c = 0; c < 4; ++c) {
    const std::complex<double> l = e.eigenvalues_1_s[static_cast<std::size_t>(c)];
    EXPECT_LT(std::abs(l * block_polynomial(m, l)), 1e-8 * std::pow(std::abs(l) + 1, 4)) << c;
    const Eigen::Vector4cd v = e.eigenvectors.col(c);
    EXPECT_LT((a * v - l * v).norm(), 1e-10 * (1 + std::abs(l))) << c;
    // normalisation: the largest component is 1 (real)
    EXPECT_NEAR(v.cwiseAbs().maxCoeff(), 1, 1e-14);
    if (c > 0) {
      const auto prev = e.eigenvalues_1_s[static_cast<std::size_t>(c - 1)];
      EXPECT_GE(prev.real(), l.real() - 1e-12) << "sorted by real part";
    }
  }
  // three modes: neutral (dx alone), a stable oscillation and a subsidence
  ASSERT_EQ(e.modes.size(), 3u);
  EXPECT_EQ(e.modes[0].kind, PitchModeKind::kNeutral);
  EXPECT_NEAR(std::abs(e.modes[0].eigenvector[0]), 1, 1e-12);
  EXPECT_LT(e.modes[0].eigenvector.tail(3).norm(), 1e-12);
  int osc = 0, sub = 0;
  for (const PitchMode &md : e.modes) {
    if (md.kind == PitchModeKind::kStableOscillation) {
      ++osc;
      EXPECT_TRUE(md.conjugate_pair);
      EXPECT_GT(md.eigenvalue_1_s.imag(), 0);
      EXPECT_NEAR(md.period_s, 2 * kPi / md.eigenvalue_1_s.imag(), 1e-14);
      EXPECT_NEAR(md.period_wingbeats, md.period_s * 29, 1e-12);
    }
    if (md.kind == PitchModeKind::kSubsidence)
      ++sub;
    if (md.kind != PitchModeKind::kNeutral) {
      // the seed's scaling: dtheta+ = 1 and dtheta'+ = lambda+ dtheta+
      EXPECT_NEAR(std::abs(md.eigenvector_plus[2] - 1.0), 0, 1e-12);
      EXPECT_NEAR(std::abs(md.eigenvector_plus[3] - md.eigenvalue_plus), 0, 1e-10);
      EXPECT_NEAR(std::abs(md.eigenvalue_plus - md.eigenvalue_1_s / 29.0), 0, 1e-14);
    }
  }
  EXPECT_EQ(osc, 1);
  EXPECT_EQ(sub, 1);
  EXPECT_TRUE(e.stable);
  // the pair sits adjacent in the eigenvalue list, positive imaginary part first
  for (int c = 0; c < 3; ++c) {
    if (e.eigenvalues_1_s[static_cast<std::size_t>(c)].imag() > 0) {
      EXPECT_NEAR(std::abs(e.eigenvalues_1_s[static_cast<std::size_t>(c + 1)] -
                           std::conj(e.eigenvalues_1_s[static_cast<std::size_t>(c)])),
                  0, 1e-12);
    }
  }
}

TEST(PitchModes, OpenLoopOscillationIsUnstable) {
  const PitchEigen e =
      analyse_pitch_modes(mean_moth_seed003().open_loop(), mean_moth_scales_seed003());
  EXPECT_FALSE(e.stable);
  bool unstable_pair = false, subsidence = false;
  for (const PitchMode &md : e.modes) {
    if (md.kind == PitchModeKind::kUnstableOscillation) {
      unstable_pair = true;
      EXPECT_NEAR(md.time_to_double_s, std::log(2.0) / md.eigenvalue_1_s.real(), 1e-14);
      EXPECT_TRUE(std::isnan(md.time_to_half_s));
      EXPECT_NEAR(e.max_real_1_s, md.eigenvalue_1_s.real(), 1e-9);
    }
    subsidence |= md.kind == PitchModeKind::kSubsidence;
  }
  EXPECT_TRUE(unstable_pair);
  EXPECT_TRUE(subsidence);
}

TEST(PitchModes, SubsidenceHalvesInItsTimeToHalf) {
  // start the (nearly linear) model exactly on the real eigenvector of the subsidence mode:
  // the pitch offset must halve at t_half
  const PitchModel m = mean_moth_seed003();
  const PitchEigen e = analyse_pitch_modes(m, mean_moth_scales_seed003());
  const PitchMode *sub = nullptr;
  for (const PitchMode &md : e.modes)
    if (md.kind == PitchModeKind::kSubsidence)
      sub = &md;
  ASSERT_NE(sub, nullptr);
  const Eigen::Vector4d v = sub->eigenvector.real() * (1e-3 / sub->eigenvector[2].real());
  PitchDisturbance d{v[0], v[1], v[2], v[3]};
  DelayedSimOptions o;
  o.duration_wingbeats = sub->time_to_half_wingbeats;
  o.steps_per_wingbeat = 200;
  const DelayedResponse r = simulate_delayed(m, 0, 0, d, o);
  ASSERT_TRUE(r.ok) << r.reason;
  // the run ends on the node at or after t_half; correct for the fraction of a step
  const double t_end = r.t_s.back();
  const double expected = 1e-3 * std::exp(sub->eigenvalue_1_s.real() * t_end);
  EXPECT_NEAR(r.theta_rad.back() - m.theta_h_rad, expected, 1e-3 * 1e-5);
  EXPECT_NEAR(expected, 0.5e-3, 0.5e-3 * 0.02);
}

TEST(PitchModes, DerivativeThresholdMatchesRouthHurwitz) {
  // with K_theta = 0 the cubic l^3 + (a + b) l^2 + a b l + g d is stable iff (a + b) a b > g d:
  // b* = (-a^2 + sqrt(a^4 + 4 a g d)) / (2 a)
  const PitchModel m = mean_moth_seed003();
  const PitchScales s = mean_moth_scales_seed003();
  const double a = m.K_xdot() / m.m_b_kg, gd = m.g_m_s2 * m.K_xdot_theta_N_s / m.Iyy_kg_m2;
  const double b = (-a * a + std::sqrt(a * a * a * a + 4 * a * gd)) / (2 * a);
  const double expected = gain_to_plus(b * m.Iyy_kg_m2, GainKind::kTorquePerAngularVelocity, s);
  EXPECT_NEAR(min_stabilising_K_thetadot_plus(m, s), expected, 1e-8);
  // unreachable: an upper limit below the threshold
  EXPECT_TRUE(std::isnan(min_stabilising_K_thetadot_plus(m, s, 0.5 * expected)));
}

TEST(PitchModes, StabilityMapIsRowMajorAndConsistent) {
  const PitchModel m = mean_moth_seed003();
  const PitchScales s = mean_moth_scales_seed003();
  const std::vector<double> kt = {0, 0.5, 1, 2.5};
  const std::vector<double> kd = {0.2, 1.0, 1.5, 3.0, 4.0};
  const StabilityMap map = stability_map(m, s, kt, kd);
  ASSERT_EQ(map.rows(), 4);
  ASSERT_EQ(map.cols(), 5);
  const double thr = min_stabilising_K_thetadot_plus(m, s);
  for (int i = 0; i < map.rows(); ++i)
    for (int j = 0; j < map.cols(); ++j) {
      PitchModel q = m;
      q.K_theta_N_m = gain_from_plus(kt[static_cast<std::size_t>(i)], GainKind::kTorquePerAngle, s);
      q.K_thetadot_a_N_m_s =
          gain_from_plus(kd[static_cast<std::size_t>(j)], GainKind::kTorquePerAngularVelocity, s) -
          q.M_thetadot_N_m_s;
      const PitchEigen e = analyse_pitch_modes(q, s);
      EXPECT_NEAR(map.at(i, j), e.max_real_1_s, 1e-9);
      EXPECT_NEAR(map.max_real_plus[static_cast<std::size_t>(i * 5 + j)], e.max_real_1_s / 29,
                  1e-10);
      if (i == 0) {
        EXPECT_EQ(map.at(i, j) < 0, kd[static_cast<std::size_t>(j)] > thr) << kd[j];
      }
    }
}

TEST(PitchModel, InvalidModelsAreReported) {
  PitchModel m = mean_moth_seed003();
  m.m_b_kg = 0;
  try {
    validate(m);
    FAIL() << "no SimError";
  } catch (const SimError &err) {
    ASSERT_FALSE(err.problems().empty());
    EXPECT_EQ(err.problems()[0].pointer, "/pitch_model/m_b_kg");
  }
  EXPECT_THROW((void)analyse_pitch_modes(m, mean_moth_scales_seed003()), SimError);
  const DelayedResponse r = simulate_delayed(m, 0, 0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("m_b_kg"), std::string::npos);
  const DelayedResponse neg = simulate_delayed(mean_moth_seed003(), -1, 0);
  EXPECT_FALSE(neg.ok);
  EXPECT_NE(neg.reason.find("tau_theta"), std::string::npos);
  EXPECT_FALSE(delay_map(m).ok);
}

// ---- delayed response ----------------------------------------------------------------------

// eqs. 21-22 written out again, integrated by Heun's method at a tiny step with the delays on
// nodes (no interpolation): an independent reference for the wiring of every delayed term
std::vector<Eigen::Vector4d> reference_response(const PitchModel &m, int lag_theta,
                                                int lag_thetadot, double h, int steps,
                                                const Eigen::Vector4d &y0, bool delay_gravity) {
  std::vector<Eigen::Vector4d> y(static_cast<std::size_t>(steps + 1), y0);
  const auto at = [&](int k) -> const Eigen::Vector4d & {
    return y[static_cast<std::size_t>(std::max(k, 0))]; // constant history before 0
  };
  const auto f = [&](const Eigen::Vector4d &cur, const Eigen::Vector4d &lt,
                     const Eigen::Vector4d &ld) {
    Eigen::Vector4d d;
    const double thg = delay_gravity ? lt[2] : cur[2];
    d[0] = cur[1];
    d[1] = -m.K_xdot() / m.m_b_kg * cur[1] + m.g_m_s2 * std::sin(thg - m.theta_h_rad);
    d[2] = cur[3];
    d[3] = (-m.K_thetadot_a_N_m_s * ld[3] - m.M_thetadot_N_m_s * cur[3] -
            m.K_theta_N_m * (lt[2] - m.theta_h_rad) - m.K_xdot_theta_N_s * cur[1]) /
           m.Iyy_kg_m2;
    return d;
  };
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector4d &cur = y[static_cast<std::size_t>(k)];
    const Eigen::Vector4d k1 = f(cur, at(k - lag_theta), at(k - lag_thetadot));
    const Eigen::Vector4d pred = cur + h * k1;
    // the predicted new node stands in for itself when a lag is 0
    const Eigen::Vector4d lt = lag_theta == 0 ? pred : at(k + 1 - lag_theta);
    const Eigen::Vector4d ld = lag_thetadot == 0 ? pred : at(k + 1 - lag_thetadot);
    y[static_cast<std::size_t>(k + 1)] = cur + 0.5 * h * (k1 + f(pred, lt, ld));
  }
  return y;
}

TEST(DelayedResponse, MatchesAnIndependentIntegrationOfEqs21And22) {
  const PitchModel m = mean_moth_seed003();
  const int per_wb = 4000; // reference steps per wingbeat
  const double h = 1 / (29.0 * per_wb);
  const PitchDisturbance d{0.0, 0.05, 15 * kDegToRad, -2.0};
  Eigen::Vector4d y0(d.x_m, d.xdot_m_s, m.theta_h_rad + d.dtheta_rad, d.thetadot_rad_s);
  for (bool gravity : {true, false}) {
    DelayedSimOptions o;
    o.duration_wingbeats = 6;
    o.steps_per_wingbeat = 40;
    o.delay_gravity = gravity;
    const DelayedResponse r = simulate_delayed(m, 1.0, 0.25, d, o);
    ASSERT_TRUE(r.ok) << r.reason;
    const auto ref = reference_response(m, per_wb, per_wb / 4, h, 6 * per_wb, y0, gravity);
    for (int wb_i = 1; wb_i <= 6; ++wb_i) {
      const auto &yr = ref[static_cast<std::size_t>(wb_i * per_wb)];
      const std::size_t k = static_cast<std::size_t>(wb_i * 40);
      EXPECT_NEAR(r.theta_rad[k], yr[2], 2e-6) << gravity << " " << wb_i;
      EXPECT_NEAR(r.thetadot_rad_s[k], yr[3], 2e-4) << gravity << " " << wb_i;
      EXPECT_NEAR(r.xdot_m_s[k], yr[1], 2e-6) << gravity << " " << wb_i;
      EXPECT_NEAR(r.x_m[k], yr[0], 2e-7) << gravity << " " << wb_i;
    }
  }
  // the delayed gravity term matters: the two readings differ
  DelayedSimOptions a, b;
  a.duration_wingbeats = b.duration_wingbeats = 6;
  b.delay_gravity = false;
  EXPECT_GT(std::abs(simulate_delayed(m, 1, 0.25, d, a).final_state[1] -
                     simulate_delayed(m, 1, 0.25, d, b).final_state[1]),
            1e-4);
}

TEST(DelayedResponse, ZeroDelayFollowsTheLinearSolution) {
  // a 0.1 deg disturbance keeps sin linear within 1e-6: y(t) = V exp(L t) V^-1 y0
  const PitchModel m = mean_moth_seed003();
  const PitchDisturbance d{1e-4, 2e-3, 0.1 * kDegToRad, 0.05};
  DelayedSimOptions o;
  o.duration_wingbeats = 29; // one second
  const DelayedResponse r = simulate_delayed(m, 0, 0, d, o);
  ASSERT_TRUE(r.ok) << r.reason;
  Eigen::EigenSolver<Eigen::Matrix4d> es(system_matrix(m));
  const Eigen::Vector4cd y0(d.x_m, d.xdot_m_s, d.dtheta_rad, d.thetadot_rad_s);
  const Eigen::Vector4cd coef = es.eigenvectors().colPivHouseholderQr().solve(y0);
  for (double t : {0.1, 0.3, 1.0}) {
    Eigen::Vector4cd e;
    for (int i = 0; i < 4; ++i)
      e[i] = std::exp(es.eigenvalues()[i] * t) * coef[i];
    const Eigen::Vector4d lin = (es.eigenvectors() * e).real();
    const std::size_t k = static_cast<std::size_t>(std::lround(t * 29 * 30));
    EXPECT_NEAR(r.theta_rad[k] - m.theta_h_rad, lin[2], 1e-6 * d.dtheta_rad) << t;
    EXPECT_NEAR(r.x_m[k], lin[0], 1e-6 * 1e-3) << t;
  }
  EXPECT_FALSE(r.unstable);
  // eq. 23 by the trapezoidal rule on the recorded series
  double sum = 0;
  for (std::size_t k = 1; k < r.t_s.size(); ++k) {
    const double e0 = r.theta_rad[k - 1] - m.theta_h_rad, e1 = r.theta_rad[k] - m.theta_h_rad;
    sum += 0.5 * (r.t_s[k] - r.t_s[k - 1]) * (e0 * e0 + e1 * e1);
  }
  EXPECT_NEAR(r.rms_pitch_rad, std::sqrt(sum / r.t_s.back()), 1e-15);
}

TEST(DelayedResponse, OpenLoopCrossesNinetyDegreesAndStops) {
  const PitchModel m = mean_moth_seed003().open_loop();
  const DelayedResponse r = simulate_delayed(m, 0, 0);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(r.unstable);
  EXPECT_GT(r.unstable_time_s, 0);
  EXPECT_LT(r.end_time_s, 70 / 29.0);
  EXPECT_NEAR(r.unstable_time_wingbeats, r.unstable_time_s * 29, 1e-12);
  EXPECT_GT(std::abs(r.final_state[2]), 90 * kDegToRad);
  // the crossing lies in the last step
  EXPECT_GT(r.unstable_time_s, r.end_time_s - 1 / (29.0 * 30) - 1e-15);
  const std::size_t n = r.theta_rad.size();
  EXPECT_LE(std::abs(r.theta_rad[n - 2]), 90 * kDegToRad);
}

TEST(DelayedResponse, ShortDelaysRefineTheStep) {
  // 0.01 wingbeat is below h = 1/30 wingbeat: the step is refined to 1/100 wingbeat
  const PitchModel m = mean_moth_seed003();
  DelayedSimOptions coarse, fine;
  coarse.duration_wingbeats = fine.duration_wingbeats = 10;
  fine.steps_per_wingbeat = 100;
  const DelayedResponse a = simulate_delayed(m, 0.01, 0.01, {}, coarse);
  const DelayedResponse b = simulate_delayed(m, 0.01, 0.01, {}, fine);
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_EQ(a.t_s.size(), 1001u);
  EXPECT_EQ(a.rms_pitch_rad, b.rms_pitch_rad);
}

TEST(DelayMap, CellsAreTheSimulationsAndTheToleranceReadsTheAxes) {
  const PitchModel m = delay_study_model(seed003_delay_gain_sets()[0], mean_moth_scales_seed003());
  DelayMapOptions o;
  o.n_tau_theta = 3;
  o.tau_theta_max_wingbeats = 3;
  o.n_tau_thetadot = 2;
  o.tau_thetadot_max_wingbeats = 0.5;
  o.sim.duration_wingbeats = 30;
  const DelayMap map = delay_map(m, o);
  ASSERT_TRUE(map.ok) << map.reason;
  ASSERT_EQ(map.rows(), 3);
  ASSERT_EQ(map.cols(), 2);
  EXPECT_EQ(map.steps_per_wingbeat, 30);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j) {
      const DelayedResponse r =
          simulate_delayed(m, map.tau_theta_wingbeats[static_cast<std::size_t>(i)],
                           map.tau_thetadot_wingbeats[static_cast<std::size_t>(j)], {}, o.sim);
      EXPECT_EQ(map.rms(i, j), r.rms_pitch_rad);
      EXPECT_EQ(map.is_unstable(i, j), r.unstable);
    }
  EXPECT_FALSE(map.is_unstable(0, 0));
  EXPECT_TRUE(map.is_unstable(2, 0)); // 3 wingbeats of angle delay: too much for set A

  DelayMap fake;
  fake.ok = true;
  fake.tau_theta_wingbeats = {0, 1, 2, 3};
  fake.tau_thetadot_wingbeats = {0, 0.5, 1};
  fake.rms_rad.assign(12, 0.1);
  fake.unstable = {0, 0, 1, //
                   0, 0, 0, //
                   1, 0, 0, //
                   0, 0, 0};
  const DelayTolerance t = delay_tolerance(fake);
  EXPECT_EQ(t.tau_theta_wingbeats, 1); // the stable cell at 3 beyond an unstable one does not count
  EXPECT_EQ(t.tau_thetadot_wingbeats, 0.5);
  fake.unstable[0] = 1;
  EXPECT_TRUE(std::isnan(delay_tolerance(fake).tau_theta_wingbeats));
}

TEST(DelayMap, CriticalDelayBracketsTheChange) {
  const PitchModel m = delay_study_model(seed003_delay_gain_sets()[0], mean_moth_scales_seed003());
  const double c = critical_delay_wingbeats(m, true, 0, 0, 3, {}, {}, 1e-3);
  ASSERT_TRUE(std::isfinite(c));
  EXPECT_FALSE(simulate_delayed(m, c - 2e-3, 0).unstable);
  EXPECT_TRUE(simulate_delayed(m, c + 2e-3, 0).unstable);
  // a bracket that does not change sign
  EXPECT_TRUE(std::isnan(critical_delay_wingbeats(m, true, 0, 0, 0.5)));
}

TEST(DelayStudy, GainSetsConvertWithTheScales) {
  const PitchScales s = mean_moth_scales_seed003();
  const auto sets = seed003_delay_gain_sets();
  const PitchModel a = delay_study_model(sets[0], s);
  EXPECT_NEAR(gain_to_plus(a.K_thetadot(), GainKind::kTorquePerAngularVelocity, s), 1.7, 1e-12);
  EXPECT_NEAR(gain_to_plus(a.K_xdot(), GainKind::kForcePerVelocity, s), 2.5, 1e-12);
  EXPECT_NEAR(a.M_thetadot_N_m_s, 1329e-9, 1e-20);
  const PitchModel c = delay_study_model(sets[2], s);
  EXPECT_NEAR(gain_to_plus(c.K_thetadot_a_N_m_s, GainKind::kTorquePerAngularVelocity, s), 3.7,
              1e-12);
  EXPECT_NEAR(gain_to_plus(c.K_theta_N_m, GainKind::kTorquePerAngle, s), 1.6, 1e-12);
}

// ---- CSV -----------------------------------------------------------------------------------

TEST(TrajectoryCsv, ParsesAndReportsLineAndColumn) {
  const TrajectoryParse ok = parse_trajectory_csv(
      "# measured\n t_s , x_m,theta_rad\r\n0,0.001,0.6\n\n0.01, 2e-3 ,0.61\r\n");
  ASSERT_TRUE(ok.ok) << ok.error;
  ASSERT_EQ(ok.data.size(), 2u);
  EXPECT_EQ(ok.data.x_m[1], 2e-3);
  EXPECT_EQ(ok.data.theta_rad[1], 0.61);

  const TrajectoryParse bad = parse_trajectory_csv("t_s,x_m,theta_rad\n0,0,0\n0.1,abc,0\n");
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ(bad.line, 3);
  EXPECT_EQ(bad.column, 2);
  EXPECT_NE(bad.error.find("x_m"), std::string::npos) << bad.error;
  EXPECT_NE(bad.error.find("line 3, column 2"), std::string::npos) << bad.error;

  const TrajectoryParse nan = parse_trajectory_csv("t_s,x_m,theta_rad\n0,0,nan\n");
  EXPECT_EQ(nan.column, 3);
  const TrajectoryParse trailing = parse_trajectory_csv("t_s,x_m,theta_rad\n0,0,1.5x\n");
  EXPECT_EQ(trailing.column, 3);
  const TrajectoryParse header = parse_trajectory_csv("t,x,theta\n0,0,0\n");
  EXPECT_FALSE(header.ok);
  EXPECT_EQ(header.line, 1);
  const TrajectoryParse order = parse_trajectory_csv("t_s,x_m,theta_rad\n0,0,0\n0,1,1\n");
  EXPECT_EQ(order.line, 3);
  EXPECT_EQ(order.column, 1);
  const TrajectoryParse fields = parse_trajectory_csv("t_s,x_m,theta_rad\n0,0\n");
  EXPECT_EQ(fields.line, 2);
  EXPECT_EQ(fields.column, 3);
  EXPECT_FALSE(parse_trajectory_csv("").ok);
}

// ---- fitting -------------------------------------------------------------------------------

// N(0, 1) by Box-Muller from mt19937_64 (fully specified, unlike std::normal_distribution)
struct Gauss {
  std::mt19937_64 rng;
  explicit Gauss(std::uint64_t seed) : rng(seed) {}
  double uniform() { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }
  double operator()() {
    return std::sqrt(-2 * std::log(uniform())) * std::cos(2 * kPi * uniform());
  }
};

// a stabilisation phase after the seed's manoeuvres: pitched 25 deg up, pitching down
const Eigen::Vector4d kStart(0, 0.15, 35 * kDegToRad + 25 * kDegToRad, -3.0);

PitchTrajectory synthesise(const PitchModel &truth, double rate_hz, double sigma_x,
                           double sigma_theta, std::uint64_t seed, double tau_t = 0,
                           double tau_d = 0) {
  PitchTrajectory d;
  const int n = static_cast<int>(std::lround(0.3 * rate_hz)) + 1;
  for (int i = 0; i < n; ++i)
    d.t_s.push_back(i / rate_hz);
  std::string why;
  EXPECT_TRUE(simulate_samples(truth, tau_t, tau_d, kStart, d.t_s, 40, d.x_m, d.theta_rad, &why))
      << why;
  Gauss g(seed);
  for (int i = 0; i < n; ++i) {
    d.x_m[static_cast<std::size_t>(i)] += sigma_x * g();
    d.theta_rad[static_cast<std::size_t>(i)] += sigma_theta * g();
  }
  return d;
}

PitchModel perturbed_start(const PitchModel &truth) {
  PitchModel s = truth;
  s.K_xdot_a_N_s_m = 1.3 * truth.K_xdot() - truth.X_xdot_N_s_m;
  s.K_thetadot_a_N_m_s = 0.8 * truth.K_thetadot_a_N_m_s;
  s.K_theta_N_m = 1.25 * truth.K_theta_N_m;
  return s;
}

Eigen::Vector3d true_gains(const PitchModel &m) {
  return {m.K_xdot(), m.K_thetadot_a_N_m_s, m.K_theta_N_m};
}

TEST(GainFit, RecoversNoiseFreeGainsExactly) {
  const PitchModel truth = mean_moth_seed003();
  const PitchTrajectory d = synthesise(truth, 500, 0, 0, 1);
  const GainFit f = fit_pitch_gains(perturbed_start(truth), d);
  ASSERT_TRUE(f.ok) << f.reason;
  const Eigen::Vector3d g = true_gains(truth);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(f.gains[i], g[i], 1e-6 * g[i]) << i;
    EXPECT_LT(f.ci95_half_width[i], 1e-6 * g[i]) << i;
  }
  EXPECT_NEAR(f.initial_state[3], kStart[3], 1e-5);
  EXPECT_NEAR(f.model.K_theta_N_m, g[2], 1e-6 * g[2]);
  EXPECT_LT(f.rms_theta_rad, 1e-8);
}

TEST(GainFit, ConfidenceIntervalsCoverTheTruthAndShrink) {
  const PitchModel truth = mean_moth_seed003();
  const Eigen::Vector3d g = true_gains(truth);
  const double sx = 0.5e-3, sth = 1 * kDegToRad;
  // coverage over 20 noise draws: 95 % intervals miss in about 1 of 20; 5 or more misses of
  // one parameter have probability 3e-4. The residuals are weighted by the noise levels, so
  // that nlinfit's equal-variance assumption holds (scaled by the ranges, the x and theta
  // residuals differ in variance and the intervals of one gain come out 20 % narrow)
  GainFitOptions weighted;
  weighted.sigma_x_m = sx;
  weighted.sigma_theta_rad = sth;
  const int draws = 20;
  Eigen::Vector3i covered = Eigen::Vector3i::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_half = Eigen::Vector3d::Zero();
  for (int k = 0; k < draws; ++k) {
    const GainFit f =
        fit_pitch_gains(perturbed_start(truth), synthesise(truth, 500, sx, sth, 100 + k), weighted);
    ASSERT_TRUE(f.ok) << f.reason;
    for (int i = 0; i < 3; ++i) {
      covered[i] += std::abs(f.gains[i] - g[i]) <= f.ci95_half_width[i];
      mean[i] += f.gains[i] / draws;
      sq[i] += f.gains[i] * f.gains[i] / draws;
      mean_half[i] += f.ci95_half_width[i] / draws;
    }
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_GE(covered[i], draws - 4) << i;
    // calibration: the spread of the estimates matches the intervals (half width ~ 1.97 sd)
    const double sd = std::sqrt(std::max(0.0, sq[i] - mean[i] * mean[i]) * draws / (draws - 1));
    const double ratio = (mean_half[i] / 1.97) / sd;
    EXPECT_GT(ratio, 0.7) << i;
    EXPECT_LT(ratio, 1.45) << i;
  }
  // a quarter of the noise: intervals about 4 times narrower; 4 times the samples: about 2
  const GainFit base = fit_pitch_gains(perturbed_start(truth), synthesise(truth, 250, sx, sth, 9));
  const GainFit quiet =
      fit_pitch_gains(perturbed_start(truth), synthesise(truth, 250, sx / 4, sth / 4, 9));
  const GainFit dense =
      fit_pitch_gains(perturbed_start(truth), synthesise(truth, 1000, sx, sth, 9));
  ASSERT_TRUE(base.ok && quiet.ok && dense.ok);
  for (int i = 0; i < 3; ++i) {
    const double r_noise = base.ci95_half_width[i] / quiet.ci95_half_width[i];
    const double r_data = base.ci95_half_width[i] / dense.ci95_half_width[i];
    EXPECT_GT(r_noise, 3.5) << i;
    EXPECT_LT(r_noise, 4.5) << i;
    EXPECT_GT(r_data, 1.6) << i;
    EXPECT_LT(r_data, 2.5) << i;
  }
}

TEST(GainFit, DelaysAreHeldAndMatter) {
  const PitchModel truth =
      delay_study_model(seed003_delay_gain_sets()[1], mean_moth_scales_seed003());
  const PitchTrajectory d = synthesise(truth, 500, 0.2e-3, 0.3 * kDegToRad, 5, 1.0, 0.25);
  GainFitOptions o;
  o.tau_theta_wingbeats = 1.0;
  o.tau_thetadot_wingbeats = 0.25;
  const GainFit f = fit_pitch_gains(perturbed_start(truth), d, o);
  ASSERT_TRUE(f.ok) << f.reason;
  const Eigen::Vector3d g = true_gains(truth);
  for (int i = 0; i < 3; ++i)
    EXPECT_LE(std::abs(f.gains[i] - g[i]), 1.5 * f.ci95_half_width[i]) << i;
  // the residual is the noise (0.3 deg); without the delays the best fit leaves a systematic
  // error on top of it (about 0.26 deg for this trajectory)
  EXPECT_NEAR(f.rms_theta_rad, 0.3 * kDegToRad, 0.15 * 0.3 * kDegToRad);
  const GainFit no_delay = fit_pitch_gains(perturbed_start(truth), d);
  EXPECT_GT(no_delay.rms_theta_rad, 1.15 * f.rms_theta_rad);
}

TEST(GainFit, FixedInitialStateAndBadInput) {
  const PitchModel truth = mean_moth_seed003();
  const PitchTrajectory d = synthesise(truth, 500, 0, 0, 1);
  GainFitOptions o;
  o.use_initial_state = true;
  o.initial_state = kStart;
  const GainFit f = fit_pitch_gains(perturbed_start(truth), d, o);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_EQ(f.lm.params.size(), 3);
  EXPECT_NEAR(f.gains[2], truth.K_theta_N_m, 1e-6 * truth.K_theta_N_m);

  PitchTrajectory short_data = d;
  short_data.t_s.resize(2);
  short_data.x_m.resize(2);
  short_data.theta_rad.resize(2);
  const GainFit bad = fit_pitch_gains(truth, short_data);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.reason.find("/trajectory"), std::string::npos) << bad.reason;
}

} // namespace pitch_test
} // namespace wb
