// Trim, stability derivatives and modes (flight/trim, flight/stability, flight/modes): the
// trimmed state balances weight and moment, an impossible trim says so, the derivatives do not
// depend on the difference step, symmetric flapping decouples the planes, the modes of a
// known matrix come out exactly, and the linear model predicts the free flight it linearises.
#include "core/rotation.hpp"
#include "flight/modes.hpp"
#include "flight/stability.hpp"
#include "flight/trim.hpp"
#include "study/flight_run.hpp"
#include "study/spec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>

namespace wb {
namespace {

FlightSetup setup_of(const std::string &preset) {
  return flight_setup(load_config({{"preset", preset}}, "."));
}

TEST(Modes, DampedOscillatorAndSubsidence) {
  // x'' + 2 zeta w x' + w^2 x = 0 with w = 3, zeta = 0.2, and y' = -0.5 y
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  A(0, 1) = 1;
  A(1, 0) = -9;
  A(1, 1) = -2 * 0.2 * 3;
  A(2, 2) = -0.5;
  const auto modes = analyse_modes(A, 2.0);
  ASSERT_EQ(modes.size(), 2u);
  const Mode &sub = modes[0], &osc = modes[1]; // least stable first: -0.5 > -0.6
  EXPECT_EQ(sub.kind, ModeKind::kSubsidence);
  EXPECT_NEAR(sub.time_to_half_or_double_s, std::log(2.0) / 0.5, 1e-12);
  EXPECT_EQ(osc.kind, ModeKind::kStableOscillation);
  EXPECT_TRUE(osc.conjugate_pair);
  EXPECT_NEAR(osc.damping_ratio, 0.2, 1e-12);
  EXPECT_NEAR(osc.period_s, 2 * kPi / (3 * std::sqrt(1 - 0.04)), 1e-12);
  EXPECT_NEAR(osc.eigenvalue_per_cycle.real(), -0.6 / 2.0, 1e-12);
  EXPECT_NEAR(osc.period_cycles, osc.period_s * 2.0, 1e-12);
  // an eigenvector satisfies A v = lambda v
  Eigen::MatrixXcd Ac = A.cast<std::complex<Real>>();
  EXPECT_LT((Ac * osc.eigenvector - osc.eigenvalue * osc.eigenvector).norm(), 1e-12);
}

TEST(Trim, FruitFlyHoverBalancesWeightAndPitchMoment) {
  CycleAverager avg(setup_of("fruitfly-flexible-hover"), 200);
  const TrimResult t = trim(avg, {});
  ASSERT_TRUE(t.trimmed) << t.reason;
  EXPECT_LT(t.residuals.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(t.loads.force_G_N.z(), avg.setup().weight_N(), 1e-6 * avg.setup().weight_N());
  // the prescribed 72 deg gives more than the weight: the trim lowers the amplitude
  EXPECT_LT(t.controls[static_cast<int>(Control::kStrokeAmplitude)], deg(72));
  EXPECT_GT(t.iterations, 0);
}

TEST(Trim, HawkmothHoverMovesAllThreeControls) {
  CycleAverager avg(setup_of("hawkmoth-hover-pitch"), 200);
  const TrimResult t = trim(avg, {});
  ASSERT_TRUE(t.trimmed) << t.reason;
  for (Control c : {Control::kStrokeAmplitude, Control::kStrokePlane, Control::kStrokeOffset})
    EXPECT_GT(std::abs(t.controls[static_cast<int>(c)] - t.initial[static_cast<int>(c)]), deg(0.3))
        << to_string(c);
  const Eigen::Vector3d r = trim_residuals(avg, t.controls, nullptr);
  EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Trim, ForwardFlightAtTheSeed000BodyAngle) {
  CycleAverager avg(setup_of("hawkmoth-forward-2.1"), 200);
  const TrimResult t = trim(avg, {});
  ASSERT_TRUE(t.trimmed) << t.reason;
  // the body still moves at 2.1 m/s: the residuals hold with the flight velocity
  EXPECT_LT(t.residuals.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_NEAR(t.controls[static_cast<int>(Control::kBodyAngle)], deg(25.8), 1e-12);
}

TEST(Trim, NoTrimWithinTheRangesSaysWhichResidualAndBound) {
  CycleAverager avg(setup_of("hawkmoth-hover-pitch"), 100);
  TrimOptions o;
  o.variables = {{Control::kStrokeAmplitude, deg(10), deg(12)},
                 {Control::kStrokePlane, -kPi / 2, kPi / 2},
                 {Control::kStrokeOffset, -kPi / 3, kPi / 3}};
  const TrimResult t = trim(avg, o);
  EXPECT_FALSE(t.trimmed);
  EXPECT_NE(t.reason.find("no trim within the allowed ranges"), std::string::npos) << t.reason;
  EXPECT_NE(t.reason.find("vertical force"), std::string::npos) << t.reason;
  EXPECT_NE(t.reason.find("stroke_amplitude at 12 deg"), std::string::npos) << t.reason;
  EXPECT_TRUE(t.at_bound[0]) << t.reason;
}

class HawkmothStability : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    avg_ = new CycleAverager(setup_of("hawkmoth-hover-pitch"), 400);
    const TrimResult t = trim(*avg_, {});
    ASSERT_TRUE(t.trimmed) << t.reason;
    trimmed_ = t.controls;
    StabilityOptions o;
    o.step_study = {0.01, 0.04};
    o.controls = {Control::kStrokeAmplitude, Control::kStrokePlane, Control::kStrokeOffset};
    result_ = new StabilityResult(analyse_stability(*avg_, trimmed_, o));
  }
  static void TearDownTestSuite() {
    delete avg_;
    delete result_;
  }
  static CycleAverager *avg_;
  static StabilityResult *result_;
  static ControlValues trimmed_;
};
CycleAverager *HawkmothStability::avg_ = nullptr;
StabilityResult *HawkmothStability::result_ = nullptr;
ControlValues HawkmothStability::trimmed_{};

TEST_F(HawkmothStability, DampingDerivativesDoNotDependOnTheStep) {
  const StabilityResult &r = *result_;
  ASSERT_EQ(r.step_study.size(), 2u);
  for (int i : {0, 4, 8}) { // X_u, Z_w, M_q: the damping terms
    const Real a = r.step_study[0].longitudinal[i], b = r.step_study[1].longitudinal[i];
    EXPECT_LT(a, 0) << kLongitudinalDerivativeNames[i];
    EXPECT_NEAR(a, b, 0.05 * std::abs(a)) << kLongitudinalDerivativeNames[i];
    EXPECT_NEAR(r.longitudinal[i], a, 0.05 * std::abs(a)) << kLongitudinalDerivativeNames[i];
  }
}

TEST_F(HawkmothStability, SymmetricFlappingDecouplesThePlanes) {
  // a longitudinal perturbation gives no side force, roll or yaw moment, and the reverse
  const Real W = avg_->setup().weight_N(), R = avg_->setup().wing.length_m;
  BodyRates b = avg_->reference_rates(trimmed_[static_cast<int>(Control::kBodyAngle)]);
  b.u += 0.1;
  b.q += 3;
  const AveragedLoads lon = avg_->evaluate(trimmed_, b);
  EXPECT_NEAR(lon.Y, 0, 1e-12 * W);
  EXPECT_NEAR(lon.L, 0, 1e-12 * W * R);
  EXPECT_NEAR(lon.N, 0, 1e-12 * W * R);
  BodyRates v = avg_->reference_rates(trimmed_[static_cast<int>(Control::kBodyAngle)]);
  BodyRates vp = v, vm = v;
  vp.v += 0.1;
  vm.v -= 0.1;
  const AveragedLoads a = avg_->evaluate(trimmed_, vp), c = avg_->evaluate(trimmed_, vm);
  EXPECT_NEAR(a.X, c.X, 1e-12 * W); // even in v
  EXPECT_NEAR(a.M, c.M, 1e-12 * W * R);
  EXPECT_GT(std::abs(a.Y - c.Y), 1e-4 * W); // and the side force does respond
}

TEST_F(HawkmothStability, SystemMatrixHasTheKinematicRowsAndAnUnstableHoverPair) {
  const Eigen::Matrix4d &A = result_->A_longitudinal;
  EXPECT_EQ(A.row(3), Eigen::RowVector4d(0, 0, 1, 0));
  const Real g = kGravity_m_s2, th = trimmed_[static_cast<int>(Control::kBodyAngle)];
  EXPECT_NEAR(A(0, 3), -g * std::cos(th), 1e-12);
  EXPECT_NEAR(A(1, 3), -g * std::sin(th), 1e-12);
  EXPECT_NEAR(A(0, 0), result_->longitudinal[0] / result_->mass_kg, 1e-12);
  // the classic hover result: an unstable oscillation and two subsidences
  ASSERT_EQ(result_->modes_longitudinal.size(), 3u);
  EXPECT_EQ(result_->modes_longitudinal[0].kind, ModeKind::kUnstableOscillation);
  EXPECT_EQ(result_->modes_longitudinal[1].kind, ModeKind::kSubsidence);
  EXPECT_EQ(result_->modes_longitudinal[2].kind, ModeKind::kSubsidence);
  // B: more amplitude, more lift (w' < 0 is up in z-down axes)
  EXPECT_LT(result_->B_longitudinal(1, 0), 0);
}

TEST_F(HawkmothStability, PoleLociStartAtTheNominalPoles) {
  ASSERT_EQ(result_->pole_loci.size(), 9u);
  const auto nominal = eigenvalues(result_->A_longitudinal);
  for (const PoleLocus &L : result_->pole_loci) {
    ASSERT_EQ(L.factors.front(), 1.0);
    EXPECT_NEAR(L.factors.back(), 2.5, 1e-12);
    for (std::size_t k = 0; k < nominal.size(); ++k)
      EXPECT_NEAR(std::abs(L.eigenvalues.front()[k] - nominal[k]), 0, 1e-9) << L.derivative;
  }
}

// The averaged linear model against the free flight it linearises: released on the flapping
// cycle from trim with a forward-velocity perturbation, the cycle means of the perturbation
// (free flight minus the unperturbed free flight) follow exp(A t) du.
TEST_F(HawkmothStability, LinearModelPredictsTheFreeFlightResponse) {
  const FlightSetup &s = avg_->setup();
  const Real f = s.frequency_hz, chi = trimmed_[static_cast<int>(Control::kBodyAngle)];
  const int steps = 100, cycles = 6;
  FlightOptions fo;
  FreeFlightModel m(s.wing, avg_->motion(trimmed_, s.body), s.aero, s.mass, fo);
  FlightState target = pitched_state(chi);
  const FlightState x0 = cycle_mean_release(m, target, 0, f, steps, 4);
  const Real du = 0.01 * result_->scales.velocity_m_s;
  const Eigen::DiagonalMatrix<Real, 3> F(1, -1, -1);
  FlightState x1 = x0;
  x1.velocity_m_s += rot_y(-chi) * (F * Vec3(du, 0, 0));
  const FreeFlightResult r0 = integrate_free_flight(m, x0, 0, f, cycles, steps);
  const FreeFlightResult r1 = integrate_free_flight(m, x1, 0, f, cycles, steps);
  ASSERT_TRUE(r0.ok && r1.ok) << r0.reason << r1.reason;
  auto theta = [&](const FlightState &x) { return x.pitch_rad(); };
  Real err2 = 0, norm2 = 0;
  for (int c = 2; c <= cycles; ++c) {
    Real mean = 0;
    for (int k = (c - 1) * steps; k < c * steps; ++k)
      mean += (theta(r1.trajectory.states[k]) - theta(r0.trajectory.states[k])) / steps;
    const Real t = (c - 0.5) / f;
    const Eigen::Vector4d lin = (result_->A_longitudinal * t).exp() * Eigen::Vector4d(du, 0, 0, 0);
    err2 += (mean - lin(3)) * (mean - lin(3));
    norm2 += lin(3) * lin(3);
  }
  EXPECT_LT(std::sqrt(err2 / norm2), 0.3);
}

} // namespace
} // namespace wb
