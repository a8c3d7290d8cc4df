// Hover trim, derivatives and modes from the 2D Navier-Stokes strip with the flexible wing
// (engine/flight/cfd_hover.hpp), at a small grid (8 cells per chord): the book-keeping of
// the analysis. The physics at resolution is the recorded seed 001 comparison
// (docs/VALIDATION.md, docs/CFD.md "Flexible wing").
#include "flight/cfd_hover.hpp"

#include "support/flexible_wing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace wb {
namespace {

FlexibleWingSetup tiny() { return wbtest::tiny_flexible_wing(); }

CfdHoverOptions quick() {
  CfdHoverOptions o;
  o.startup_cycles = 1;
  o.settle_cycles = 0;
  o.average_cycles = 1;
  o.trim = false;
  o.chord_snapshots = 4;
  return o;
}

TEST(CfdHover, RunsTheCyclesItsEstimateCounts) {
  CfdHoverOptions o = quick();
  o.free_flight_cycles = 1;
  o.derivative_settle_cycles = 1; // each derivative case: 1 held + 1 averaged
  const FlexibleWingSetup s = tiny();
  const CfdHoverResult r = analyse_cfd_hover(s, FlapControls{}, o);
  ASSERT_TRUE(r.ok) << r.failure;
  const long long n = r.scales.steps_per_cycle;
  EXPECT_EQ(r.flexible.steps + r.rigid.steps, cfd_hover_cycles(o) * n);
  // startup 1, derivatives 6 x 2, free flight 1, per wing
  EXPECT_EQ(r.flexible.steps, 14 * n);
  EXPECT_EQ(r.rigid.steps, 14 * n);
  EXPECT_EQ(r.flexible.free_flight.size(), 1u);
  EXPECT_EQ(r.flexible.hover_chords.size(), 4u);
  EXPECT_EQ(r.flexible.perturbed_chords.size(), 4u);
  EXPECT_EQ(r.flexible.hover_chords[0].size(), static_cast<std::size_t>(s.elements + 1));
}

TEST(CfdHover, RigidWingFliesTheFlexibleWingsHoverPitch) {
  CfdHoverOptions o = quick();
  o.derivatives = false;
  const CfdHoverResult r = analyse_cfd_hover(tiny(), FlapControls{}, o);
  ASSERT_TRUE(r.ok) << r.failure;
  const auto &f = r.flexible.hover_samples, &g = r.rigid.hover_samples;
  ASSERT_EQ(f.size(), g.size());
  Real amplitude = 0;
  for (std::size_t k = 0; k < f.size(); ++k) {
    // the same phase of the same kinematics; the spline interpolates its knots exactly
    EXPECT_NEAR(std::fmod(f[k].tau, 1.0), std::fmod(g[k].tau, 1.0), 1e-9);
    EXPECT_NEAR(g[k].passive_pitch_rad, f[k].passive_pitch_rad, 1e-9) << k;
    amplitude = std::max(amplitude, std::abs(f[k].passive_pitch_rad));
  }
  EXPECT_GT(amplitude, 0.2);
  EXPECT_NEAR(r.rigid.mean_subiterations, 1.0, 1e-12);
  EXPECT_GT(r.flexible.mean_subiterations, 1.0);
}

TEST(CfdHover, DerivativesBuildSeed001sSystemMatrix) {
  const FlexibleWingSetup s = tiny();
  CfdHoverOptions o = quick();
  o.rigid_comparison = false;
  const CfdHoverResult r = analyse_cfd_hover(s, FlapControls{}, o);
  ASSERT_TRUE(r.ok) << r.failure;
  const auto &a = r.flexible;
  for (Real d : a.derivatives)
    EXPECT_TRUE(std::isfinite(d));
  // seed 001 eq. 2.4 (flight-dynamics axes, theta0 = 0)
  EXPECT_DOUBLE_EQ(a.A(0, 0), a.derivatives[0] / s.mass_kg);
  EXPECT_DOUBLE_EQ(a.A(1, 1), a.derivatives[4] / s.mass_kg);
  EXPECT_DOUBLE_EQ(a.A(2, 2), a.derivatives[8] / s.Iyy_kg_m2);
  EXPECT_DOUBLE_EQ(a.A(0, 3), -s.gravity_m_s2);
  EXPECT_DOUBLE_EQ(a.A(3, 2), 1.0);
  EXPECT_DOUBLE_EQ(a.derivatives_per_mass[6], a.derivatives[6] / s.Iyy_kg_m2);
  int count = 0;
  for (const auto &m : a.modes)
    count += m.conjugate_pair ? 2 : 1;
  EXPECT_EQ(count, 4);
  EXPECT_EQ(a.stable, a.max_real_part_per_s < 0);
  // the trace of A is the sum of its eigenvalues
  Real sum = 0;
  for (const auto &m : a.modes)
    sum += (m.conjugate_pair ? 2 : 1) * m.eigenvalue.real();
  EXPECT_NEAR(sum, a.A.trace(), 1e-9 * a.A.cwiseAbs().maxCoeff());
}

// several starts: the six cases from the ends of successive hover cycles, their mean and the
// standard error of that mean; the first start is the one-start analysis exactly, and what
// follows (the free flight) starts from the same trimmed state
TEST(CfdHover, DerivativeStartsGiveTheMeanAndItsStandardError) {
  const FlexibleWingSetup s = tiny();
  CfdHoverOptions o = quick();
  o.rigid_comparison = false;
  o.free_flight_cycles = 1;
  const CfdHoverResult one = analyse_cfd_hover(s, FlapControls{}, o);
  ASSERT_TRUE(one.ok) << one.failure;
  EXPECT_TRUE(one.flexible.derivative_samples.empty());
  for (Real e : one.flexible.derivative_std_error)
    EXPECT_EQ(e, 0);
  o.derivative_starts = 2;
  std::vector<std::string> stages;
  o.progress = [&](const std::string &stage, Real) { stages.push_back(stage); };
  const CfdHoverResult r = analyse_cfd_hover(s, FlapControls{}, o);
  ASSERT_TRUE(r.ok) << r.failure;
  const auto &a = r.flexible;
  const long long n = r.scales.steps_per_cycle;
  // startup 1, 2 starts x 6 cases, 1 hover cycle between the starts, free flight 1
  EXPECT_EQ(a.steps, 15 * n);
  EXPECT_EQ(a.steps, cfd_hover_cycles(o) * n);
  ASSERT_EQ(a.derivative_samples.size(), 2u);
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(a.derivative_samples[0][i], one.flexible.derivatives[i]) << i;
    const Real x0 = a.derivative_samples[0][i], x1 = a.derivative_samples[1][i];
    // the mean, and s / sqrt(n) with s^2 = sum (x - mean)^2 / (n - 1): |x1 - x0| / 2 for two
    EXPECT_NEAR(a.derivatives[i], (x0 + x1) / 2, 1e-12 * std::abs(x0 + x1)) << i;
    EXPECT_NEAR(a.derivative_std_error[i], std::abs(x1 - x0) / 2, 1e-9 * std::abs(x1 - x0)) << i;
    const Real scale = i < 6 ? s.mass_kg : s.Iyy_kg_m2;
    EXPECT_DOUBLE_EQ(a.derivatives_per_mass[i], a.derivatives[i] / scale);
    EXPECT_DOUBLE_EQ(a.derivative_std_error_per_mass[i], a.derivative_std_error[i] / scale);
  }
  // the hover wake changes from cycle to cycle, so the starts differ
  EXPECT_NE(a.derivative_samples[1][0], a.derivative_samples[0][0]);
  EXPECT_GT(a.derivative_std_error[0], 0);
  // the system matrix is the mean's
  EXPECT_DOUBLE_EQ(a.A(0, 0), a.derivatives[0] / s.mass_kg);
  // the free flight starts from the trimmed state, not from the last start
  ASSERT_EQ(a.free_flight.size(), 1u);
  EXPECT_EQ(a.free_flight[0].body.u_m_s, one.flexible.free_flight[0].body.u_m_s);
  EXPECT_EQ(a.free_flight[0].body.q_rad_s, one.flexible.free_flight[0].body.q_rad_s);
  EXPECT_NE(
      std::find(stages.begin(), stages.end(), "flexible wing: derivatives in q (start 2 of 2)"),
      stages.end());
}

TEST(CfdHover, TrimMovesTheLiftTowardsTheWeight) {
  CfdHoverOptions o = quick();
  o.startup_cycles = 2;
  o.settle_cycles = 1;
  o.trim = true;
  o.max_trim_iterations = 2;
  o.max_step_rad = 10 * kPi / 180;
  o.derivatives = false;
  o.rigid_comparison = false;
  std::vector<Real> fractions;
  o.progress = [&](const std::string &, Real f) { fractions.push_back(f); };
  FlapControls c;
  c.amplitude_rad = 55 * kPi / 180; // lift about (55/72)^2 of the weight
  const CfdHoverResult r = analyse_cfd_hover(tiny(), c, o);
  ASSERT_TRUE(r.ok) << r.failure;
  const auto &h = r.flexible.trim_history;
  ASSERT_GE(h.size(), 3u);
  // the vertical residual (-Z - W) / W starts well below zero and shrinks
  EXPECT_LT(h[1].residuals[1], -0.2);
  EXPECT_LT(std::abs(r.flexible.residuals[1]), 0.8 * std::abs(h[1].residuals[1]));
  EXPECT_GT(r.flexible.controls.amplitude_rad, c.amplitude_rad);
  // progress over a trim with Newton steps: monotone, at 1 at the end, within the bound
  const long long cycles = r.flexible.steps / r.scales.steps_per_cycle;
  EXPECT_LE(cycles, cfd_hover_cycles(o));
  EXPECT_GT(cycles, o.startup_cycles + 4LL * (o.settle_cycles + o.average_cycles));
  ASSERT_FALSE(fractions.empty());
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
}

// cfd_hover_cycles bounds the trim by all its iterations; a trim that needs fewer gives the
// rest back, so progress still ends at 1 rather than at the fraction of the bound that ran
TEST(CfdHover, ProgressEndsAtOneWhenTheTrimConvergesEarly) {
  CfdHoverOptions o = quick();
  o.trim = true;
  o.trim_tolerance = 100; // the start is trimmed: no trim cycles at all
  o.derivatives = false;
  o.rigid_comparison = false;
  std::vector<Real> fractions;
  o.progress = [&](const std::string &, Real f) { fractions.push_back(f); };
  const CfdHoverResult r = analyse_cfd_hover(tiny(), FlapControls{}, o);
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_TRUE(r.flexible.trimmed);
  EXPECT_GT(cfd_hover_cycles(o), o.startup_cycles); // the bound counts the trim
  // one report per startup cycle and one when the trim gives its cycles back
  ASSERT_EQ(fractions.size(), static_cast<std::size_t>(o.startup_cycles) + 1);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_DOUBLE_EQ(fractions.back(), 1.0);

  // a stop asked for in the last startup report ends the analysis before the trim's report
  fractions.clear();
  o.stop = [&] { return fractions.size() >= static_cast<std::size_t>(o.startup_cycles); };
  const CfdHoverResult stopped = analyse_cfd_hover(tiny(), FlapControls{}, o);
  EXPECT_FALSE(stopped.ok);
  EXPECT_EQ(stopped.failure, "stopped");
  EXPECT_EQ(fractions.size(), static_cast<std::size_t>(o.startup_cycles));
}

TEST(CfdHover, StopAbandonsTheAnalysis) {
  CfdHoverOptions o = quick();
  int calls = 0;
  o.progress = [&](const std::string &, Real) { ++calls; };
  o.stop = [&] { return calls >= 2; };
  const CfdHoverResult r = analyse_cfd_hover(tiny(), FlapControls{}, o);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.failure, "stopped");
  EXPECT_EQ(calls, 2);
}

} // namespace
} // namespace wb
