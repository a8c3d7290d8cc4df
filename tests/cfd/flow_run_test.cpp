// run_flow (engine/cfd/flow_run.hpp): output times are hit exactly, progress is reported by
// simulated time, the stop flag cancels before the next step, numerical failure ends the run
// with its reason and the last good time, and the estimate scales as the solver's rule says.
#include "cfd/flow_run.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <vector>

namespace {

using namespace wb;
using namespace wb::cfd;

FlowConfig<2> small_box(Real nu = 0.05) {
  FlowConfig<2> c;
  c.cells = {24, 24};
  c.h_m = 2 * kPi / 24;
  c.viscosity_m2_s = nu;
  return c;
}

VecD<2> vortex(const VecD<2> &x) {
  return VecD<2>(std::sin(x[0]) * std::cos(x[1]), -std::cos(x[0]) * std::sin(x[1]));
}

TEST(FlowRun, TakesOutputsAtTheFirstStepEndAfterEachTimeAndReportsProgress) {
  FlowSolver<2> s(small_box());
  s.set_velocity(vortex);
  FlowRunOptions<2> o;
  o.duration_s = 1.0;
  o.output_times_s = {0.0, 0.25, 0.5123, 1.0, 2.0}; // 2.0 lies beyond the run
  std::vector<Real> seen;
  o.on_output = [&](const FlowSolver<2> &f, Real) { seen.push_back(f.time()); };
  std::vector<double> fractions;
  o.progress = [&](double f, const std::string &msg) {
    fractions.push_back(f);
    EXPECT_NE(msg.find("CFL"), std::string::npos);
  };
  o.sample_interval_s = 0.1;
  const auto r = run_flow(s, o);
  ASSERT_EQ(r.status, FlowRunResult<2>::Status::kOk) << r.reason;
  ASSERT_EQ(seen.size(), 4u);
  // no step is shortened (a short step's force jumps): each output within one step after
  const Real dt = r.history.back().dt_s;
  EXPECT_EQ(seen[0], 0.0);
  for (const auto &[k, t] : std::vector<std::pair<int, Real>>{{1, 0.25}, {2, 0.5123}, {3, 1.0}}) {
    EXPECT_GE(seen[static_cast<std::size_t>(k)], t - 1e-12);
    EXPECT_LT(seen[static_cast<std::size_t>(k)], t + 1.01 * dt);
  }
  EXPECT_GE(s.time(), 1.0 - 1e-12);
  EXPECT_LT(s.time(), 1.0 + 1.01 * dt);
  ASSERT_FALSE(fractions.empty());
  EXPECT_NEAR(fractions.back(), 1.0, 1e-9);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  // samples every 0.1 s (about 10), each with the step's diagnostics
  EXPECT_GE(r.history.size(), 9u);
  EXPECT_LE(r.history.size(), 12u);
  EXPECT_GT(r.history.front().cfl, 0);
  EXPECT_LT(r.max_divergence_1_s, 1e-10);
}

TEST(FlowRun, StopFlagCancelsBetweenSteps) {
  FlowSolver<2> s(small_box());
  s.set_velocity(vortex);
  std::atomic<bool> stop{false};
  FlowRunOptions<2> o;
  o.duration_s = 10.0;
  o.stop = &stop;
  long steps = 0;
  o.before_step = [&](FlowSolver<2> &, Real, Real) {
    if (++steps == 5)
      stop = true;
  };
  const auto r = run_flow(s, o);
  EXPECT_EQ(r.status, FlowRunResult<2>::Status::kCancelled);
  EXPECT_EQ(r.steps, 5);
  EXPECT_NE(r.reason.find("cancelled"), std::string::npos);
}

TEST(FlowRun, DivergenceEndsTheRunWithItsReasonAndTheLastGoodTime) {
  auto c = small_box(1e-8);
  c.cfl = 20; // far beyond the stability limit of RK3 with central differences
  FlowSolver<2> s(c);
  s.set_velocity(vortex);
  FlowRunOptions<2> o;
  o.duration_s = 1000.0;
  const auto r = run_flow(s, o);
  ASSERT_EQ(r.status, FlowRunResult<2>::Status::kFailed);
  EXPECT_NE(r.reason.find("last good time"), std::string::npos) << r.reason;
  EXPECT_TRUE(r.reason.find("diverged") != std::string::npos ||
              r.reason.find("non-finite") != std::string::npos)
      << r.reason;
  EXPECT_GT(r.steps, 1);
  EXPECT_LT(r.last_good_time_s, s.time());
}

TEST(FlowRun, EstimateFollowsTheTimeStepRule) {
  FlowConfig<2> c;
  c.cells = {512, 256};
  c.h_m = 1.0 / 32;
  c.viscosity_m2_s = 0.01;
  c.reference_speed_m_s = 1;
  const auto e = estimate_flow(c, 10.0, 1.5);
  // dt = 0.5 h / (2 x 1.5) = h / 6 (the viscous limit h^2 / (8 nu) = 0.0122 s is longer)
  EXPECT_NEAR(e.steps, std::ceil(10.0 / (c.h_m / 6)), 1);
  EXPECT_NEAR(e.cell_steps, e.steps * 512 * 256, 1);
  EXPECT_NEAR(e.seconds, e.cell_steps * kNsPerCellStep * 1e-9, 1e-9);
  EXPECT_EQ(e.bytes, FlowSolver<2>::estimate_bytes({512, 256}));
  // ten padded fields (u, u0, w, chi per component; p_mean, chi_c), the last pressure of the
  // pressure increment (the default) and the FFT buffers
  EXPECT_GT(e.bytes, 512u * 256 * 12 * 8);
  EXPECT_EQ(e.bytes, FlowSolver<2>::estimate_bytes({512, 256}, 1, false) + 512u * 256 * 8);
  // the vorticity sponge's summed streamfunction, one field more (only with a sponge)
  FlowConfig<2> v = c;
  v.vorticity_sponge = true;
  EXPECT_EQ(estimate_flow(v, 10.0, 1.5).bytes, e.bytes);
  v.sponge_width_m = 1;
  EXPECT_EQ(estimate_flow(v, 10.0, 1.5).bytes, e.bytes + 512u * 256 * 8);
  c.threads = 2;
  const auto e2 = estimate_flow(c, 10.0, 1.5);
  EXPECT_NEAR(e2.seconds, e.seconds / (1 + kThreadGain), 1e-9);
  // two threads: the Poisson solver's per-thread scratch and 16-column blocks, a little more
  EXPECT_EQ(e2.bytes, FlowSolver<2>::estimate_bytes({512, 256}, 2));
  EXPECT_GT(e2.bytes, e.bytes);
  EXPECT_LT(static_cast<double>(e2.bytes), 1.05 * static_cast<double>(e.bytes));
}

} // namespace
