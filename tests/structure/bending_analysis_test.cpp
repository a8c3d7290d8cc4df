// The spanwise-bending time loop (engine/structure/bending_analysis.hpp): its per-blade loads
// against the blade-element model's wing totals, seed 002's A7 inertia, linearity in the
// compliance, bins, cancellation, progress and invalid input.
#include "structure/bending_analysis.hpp"
#include "study/spec.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>

namespace wb {
namespace {

// the blowfly preset (seed 002), still air: the loads of the bending analysis are compared
// with those of the model itself, so the downwash does not matter here
struct Fly {
  RunConfig cfg = load_config({{"preset", "blowfly-lehmann"}}, ".");
  WingMotion motion{cfg.angles, cfg.body, cfg.insect.body.hinge_right_m};
};

BendingResult analyse(const Fly &f, BendingOptions o = {}, const BendingControl &c = {}) {
  return analyze_spanwise_bending(f.cfg.insect.wing, f.motion, f.cfg.aero, f.cfg.frequency_hz, o,
                                  c);
}

const Wing &wing_of() {
  static const Fly f;
  return f.cfg.insect.wing;
}

Real max_abs(const std::vector<Real> &v) {
  Real m = 0;
  for (Real x : v)
    m = std::max(m, std::abs(x));
  return m;
}

TEST(BendingAnalysis, BladeLoadsSumToTheWingLoads) {
  const Fly f;
  BendingOptions o;
  o.steps_per_cycle = 200;
  const BendingResult r = analyse(f, o);
  ASSERT_EQ(r.status, BendingStatus::kSucceeded) << r.error;
  BladeElementModel bem(f.cfg.insect.wing, f.cfg.aero);
  WingState ws;
  WingLoads ld;
  const Real fi_peak = max_abs(r.series.normal_inertial_force_N);
  const Real fa_peak = max_abs(r.series.normal_aero_force_N);
  for (std::size_t k = 0; k < r.series.rows(); k += 7) {
    f.motion.state(r.series.t_s[k], Side::kRight, ws);
    bem.evaluate(ws, ld);
    // d'Alembert load of the blade masses = -(m a_cm) . e_n of the rigid wing
    EXPECT_NEAR(r.series.normal_inertial_force_N[k], -ld.f_inertial.dot(ws.e_n), 1e-9 * fi_peak);
    EXPECT_NEAR(r.series.normal_aero_force_N[k],
                (ld.f_trans + ld.f_rot + ld.f_added_mass).dot(ws.e_n), 1e-9 * fa_peak);
    // the root moment of strip loads is sum F_j r_j, the model's aerodynamic hinge moment
    // about the chord axis: M . e_c = -hand sum r F_n (aero/blade_element.cpp)
    const Real m_peak = max_abs(r.series.root_moment_aero_Nm);
    EXPECT_NEAR(r.series.root_moment_aero_Nm[k], -ws.hand * ld.m_aero_hinge.dot(ws.e_c),
                1e-9 * m_peak);
    EXPECT_NEAR(r.series.root_moment_Nm[k],
                r.series.root_moment_aero_Nm[k] + r.series.root_moment_inertial_Nm[k],
                1e-12 * m_peak);
  }
}

TEST(BendingAnalysis, FullInertiaAgreesWithSeed002A7AtThePeak) {
  // A7 (from A3 and A4) keeps the stroke acceleration and rotation terms; at the reversal they
  // are all there is, so the peaks agree; mid-stroke the full form adds a small centripetal part
  const BendingResult r = analyse(Fly{});
  ASSERT_EQ(r.status, BendingStatus::kSucceeded);
  const Real full = max_abs(r.series.normal_inertial_force_N);
  const Real a7 = max_abs(r.series.normal_inertial_force_A7_N);
  EXPECT_NEAR(full, a7, 0.01 * a7);
  EXPECT_NEAR(r.summary.peak_normal_inertial_force_N, full, 1e-15);
}

TEST(BendingAnalysis, DeflectionAndEnergyScaleWithCompliance) {
  const Fly f;
  BendingOptions a, b;
  a.steps_per_cycle = b.steps_per_cycle = 100;
  b.stiffness = SpanwiseStiffness::logistic(66.0e-9, 1.70, 4.10); // twice as stiff
  const BendingResult ra = analyse(f, a), rb = analyse(f, b);
  ASSERT_EQ(ra.status, BendingStatus::kSucceeded);
  ASSERT_EQ(rb.status, BendingStatus::kSucceeded);
  for (std::size_t k = 0; k < ra.series.rows(); k += 9) {
    EXPECT_NEAR(rb.series.root_moment_Nm[k], ra.series.root_moment_Nm[k], 1e-18); // loads
    EXPECT_NEAR(rb.series.tip_deflection_m[k], 0.5 * ra.series.tip_deflection_m[k], 1e-15);
    EXPECT_NEAR(rb.series.tip_deflection_beam_m[k], 0.5 * ra.series.tip_deflection_beam_m[k],
                1e-15);
    EXPECT_NEAR(rb.series.epe_J[k], 0.5 * ra.series.epe_J[k], 1e-18);
  }
  EXPECT_NEAR(rb.summary.deformation_power_W, 0.5 * ra.summary.deformation_power_W, 1e-15);
}

TEST(BendingAnalysis, HalfStrokesAndSummaryAreConsistent) {
  const BendingResult r = analyse(Fly{});
  ASSERT_EQ(r.status, BendingStatus::kSucceeded);
  const BendingSummary &s = r.summary;
  EXPECT_TRUE(s.reversals_found);
  EXPECT_NEAR(s.downstroke_start_cycle, 0.0, 1e-12); // tau = 0: dorsal reversal
  EXPECT_NEAR(s.upstroke_start_cycle, 0.5, 1e-12);
  // dorsal bending in the downstroke, ventral in the upstroke (seed 002 Fig. 6H, I)
  EXPECT_GT(s.root_moment_accel_down_Nm, 0);
  EXPECT_LT(s.root_moment_accel_up_Nm, 0);
  EXPECT_GT(std::abs(s.root_moment_accel_down_Nm), std::abs(s.root_moment_decel_down_Nm));
  EXPECT_NEAR(0.5 * (s.mean_epe_down_J + s.mean_epe_up_J), s.mean_epe_J, 1e-6 * s.mean_epe_J);
  EXPECT_NEAR(s.deformation_power_W, 0.8 * s.mean_epe_J * 150, 1e-15);
  EXPECT_GE(s.max_epe_down_J, s.mean_epe_down_J);
  // the exact beam bends further than seed 002's end-loaded blades
  EXPECT_GT(s.max_tip_deflection_beam_down_deg, s.max_tip_deflection_down_deg);
  // mean |A13| over a half stroke: about the kinetic energy of the stroke, 1/2 sum m r^2
  // phi'_max^2, gained over the quarter cycle of acceleration (4 KE f); A13 also carries the
  // rotation term of A3 times phi' r, which is not a time derivative, hence 10 %
  Real I = 0;
  for (const auto &b : wing_of().blades)
    I += b.mass_kg * b.r_m * b.r_m;
  const Real w = max_abs(r.series.phi_rate_rad_s);
  EXPECT_NEAR(s.inertial_power_down_W, 4 * 0.5 * I * w * w * 150, 0.1 * s.inertial_power_down_W);
  EXPECT_NEAR(s.inertial_power_up_W, 4 * 0.5 * I * w * w * 150, 0.1 * s.inertial_power_up_W);
  for (const auto &[k, v] : s.entries())
    EXPECT_TRUE(std::isfinite(v)) << k;
}

TEST(BendingAnalysis, ProfilesAreBinMeansOfTheSeries) {
  BendingOptions o;
  o.steps_per_cycle = 200;
  o.profile_bins = 10;
  const BendingResult r = analyse(Fly{}, o);
  ASSERT_EQ(r.status, BendingStatus::kSucceeded);
  const SpanwiseProfiles &p = r.profiles;
  ASSERT_EQ(p.bins, 10);
  ASSERT_EQ(p.blades(), 9u);
  for (const auto &c : p.columns())
    EXPECT_EQ(c.values->size(), 90u) << c.name;
  // trapezoids: the samples on the bin edges count half to each bin
  for (int b = 0; b < 10; ++b) {
    Real s = 0, blades = 0;
    for (int k = 20 * b; k <= 20 * (b + 1); ++k)
      s += (k == 20 * b || k == 20 * (b + 1) ? 0.5 : 1.0) *
           r.series.normal_aero_force_N[static_cast<std::size_t>(k % 200)];
    for (std::size_t j = 0; j < 9; ++j)
      blades += p.normal_aero_force_N[static_cast<std::size_t>(b) * 9 + j];
    EXPECT_NEAR(blades, s / 20, 1e-12) << b;
  }
  for (const auto &c : r.series.columns())
    EXPECT_EQ(c.values->size(), 200u) << c.name;
}

TEST(BendingAnalysis, TimeStepConvergence) {
  BendingOptions a, b;
  a.steps_per_cycle = 400;
  b.steps_per_cycle = 1600;
  const BendingResult ra = analyse(Fly{}, a), rb = analyse(Fly{}, b);
  EXPECT_NEAR(ra.summary.mean_epe_J, rb.summary.mean_epe_J, 0.01 * rb.summary.mean_epe_J);
  EXPECT_NEAR(ra.summary.root_moment_accel_down_Nm, rb.summary.root_moment_accel_down_Nm,
              0.01 * rb.summary.root_moment_accel_down_Nm);
  EXPECT_NEAR(ra.summary.max_tip_deflection_down_deg, rb.summary.max_tip_deflection_down_deg, 0.5);
}

TEST(BendingAnalysis, AWingAtRestDoesNotBend) {
  Fly f;
  f.cfg.angles.phi = std::make_shared<ConstantProgram>(0.0);
  f.cfg.angles.eta = std::make_shared<ConstantProgram>(deg(40));
  f.motion = WingMotion(f.cfg.angles, f.cfg.body, f.cfg.insect.body.hinge_right_m);
  BendingOptions o;
  o.steps_per_cycle = 40;
  const BendingResult r = analyse(f, o);
  ASSERT_EQ(r.status, BendingStatus::kSucceeded);
  EXPECT_FALSE(r.summary.reversals_found);
  EXPECT_EQ(max_abs(r.series.root_moment_Nm), 0.0);
  EXPECT_EQ(r.summary.mean_epe_J, 0.0);
}

TEST(BendingAnalysis, StopFlagAndProgress) {
  const Fly f;
  BendingOptions o;
  o.steps_per_cycle = 50;
  int calls = 0;
  double last = 0;
  BendingControl c;
  c.progress = [&](double x, const std::string &) {
    ++calls;
    EXPECT_GT(x, last);
    last = x;
  };
  EXPECT_EQ(analyse(f, o, c).status, BendingStatus::kSucceeded);
  EXPECT_EQ(calls, 50);
  EXPECT_DOUBLE_EQ(last, 1.0);
  std::atomic<bool> stop{true};
  BendingControl s;
  s.stop = &stop;
  const BendingResult r = analyse(f, o, s);
  EXPECT_EQ(r.status, BendingStatus::kCancelled);
  EXPECT_NE(r.error.find("cancelled"), std::string::npos);
}

TEST(BendingAnalysis, InvalidInputIsReportedNotThrown) {
  const Fly f;
  BendingOptions o;
  o.elastic_efficiency = 1.5;
  o.steps_per_cycle = 2;
  o.thickness_m = {1e-5, 1e-5};
  o.stiffness = SpanwiseStiffness::table({1e-3, 2e-3}, {1e-9, 0});
  const BendingResult r = analyse(f, o);
  EXPECT_EQ(r.status, BendingStatus::kInvalidInput);
  auto has = [&](const std::string &ptr) {
    return std::any_of(r.problems.begin(), r.problems.end(),
                       [&](const Problem &p) { return p.pointer == ptr; });
  };
  EXPECT_TRUE(has("/elastic_efficiency"));
  EXPECT_TRUE(has("/steps_per_cycle"));
  EXPECT_TRUE(has("/thickness_m"));
  EXPECT_TRUE(has("/stiffness/ei_Nm2/1"));
  EXPECT_NE(r.error.find("elastic efficiency"), std::string::npos);
  const BendingResult z = analyze_spanwise_bending(f.cfg.insect.wing, f.motion, f.cfg.aero, 0);
  EXPECT_EQ(z.status, BendingStatus::kInvalidInput);
}

} // namespace
} // namespace wb
