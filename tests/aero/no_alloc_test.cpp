// Heap allocations of the time loop (docs/PERFORMANCE.md): WingMotion::state and
// BladeElementModel::evaluate must not allocate after construction, and run_quasi_steady
// must allocate a number of times that does not grow with steps_per_cycle.
//
// The global operator new / delete of the whole test_aero executable are replaced by counting
// ones (tests/support/alloc_counter.hpp; this is the one file of test_aero that includes it).
#include "aero/blade_element.hpp"
#include "kinematics/angle_program.hpp"
#include "kinematics/wing_motion.hpp"
#include "model/wing.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

using wbtest::AllocationCounter;

namespace wb {
namespace {

// every element term on, Magnus included
AeroOptions all_terms() {
  AeroOptions o;
  o.rotational = RotationalModel::kTheory;
  o.added_mass = true;
  o.magnus = true;
  o.translational = true;
  o.inertia = true;
  return o;
}

// 1000 steps of state() + evaluate() for both wings after one warm-up step
long long time_loop_allocations(const WingMotion &motion, const Wing &wing, const AeroOptions &opt,
                                Real frequency_hz) {
  BladeElementModel bem[2] = {BladeElementModel(wing, opt), BladeElementModel(wing, opt)};
  WingState ws;
  WingLoads ld;
  const Real dt = 1.0 / (frequency_hz * 1000);
  for (int side = 0; side < 2; ++side) { // warm-up
    motion.state(0.0, static_cast<Side>(side), ws);
    bem[side].evaluate(ws, ld);
  }
  Real sink = 0;
  AllocationCounter counter;
  for (int k = 0; k < 1000; ++k)
    for (int side = 0; side < 2; ++side) {
      motion.state(static_cast<Real>(k) * dt, static_cast<Side>(side), ws);
      bem[side].evaluate(ws, ld);
      sink += ld.f_aero.z() + ld.f_inertial.z();
    }
  const long long n = counter.stop();
  EXPECT_TRUE(std::isfinite(sink));
  return n;
}

TEST(NoAlloc, CounterSeesAllocations) {
  // the replacement is in effect and counts every form (otherwise zero would prove nothing)
  AllocationCounter counter;
  auto a = std::make_unique<double>(1.0);
  auto b = std::make_unique<double[]>(16);
  std::vector<Real> v(100);
  struct alignas(64) Wide {
    double x[8];
  };
  auto c = std::make_unique<Wide>();
  void *d = ::operator new(8, std::nothrow);
  ::operator delete(d, std::nothrow);
  EXPECT_EQ(counter.stop(), 5);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(c.get()) % 64, 0u);
}

TEST(NoAlloc, TimeLoopFourierKinematicsAllTerms) {
  const Real f = 150;
  WingAngles angles;
  angles.phi = std::make_shared<FourierProgram>(f, 0.0, std::vector<Real>{deg(-65), 0, deg(-4)},
                                                std::vector<Real>{0, deg(2), 0});
  angles.theta = std::make_shared<FourierProgram>(f, deg(2), std::vector<Real>{0, deg(6)},
                                                  std::vector<Real>{deg(1), 0});
  angles.eta = std::make_shared<FourierProgram>(f, deg(90), std::vector<Real>{deg(3)},
                                                std::vector<Real>{deg(-45), 0, deg(-9)});
  BodyMotion body;
  body.body_angle_rad = deg(30);
  body.pitch_rate_rad_s = 0.5;
  body.stroke_plane_body_rad = deg(-30);
  body.velocity_m_s = Vec3(0.5, 0, 0.1);
  body.wind_m_s = Vec3(-0.2, 0.1, 0);
  const WingMotion motion(angles, body, Vec3(0, -1.5e-3, 0));
  const Wing wing = elliptic_wing(8.42e-3, 2.9e-3, 0.286, 2.39e-7, 20);
  EXPECT_EQ(time_loop_allocations(motion, wing, all_terms(), f), 0);
  AeroOptions walker = all_terms();
  walker.three_quarter_chord_stream = true;
  walker.added_mass_form = AeroOptions::AddedMassForm::kNormalRate;
  EXPECT_EQ(time_loop_allocations(motion, wing, walker, f), 0);
}

TEST(NoAlloc, TimeLoopEveryPreset) {
  // every shipped preset, i.e. every angle-program type the presets use
  ASSERT_FALSE(presets().empty());
  for (const auto &[id, doc] : presets()) {
    SCOPED_TRACE(id);
    const RunConfig cfg = load_config(Json{{"preset", id}}, ".");
    if (cfg.cfd.enabled || cfg.flexible_wing.enabled)
      continue; // a CFD preset has no wing (tests/cfd test the solver's allocations)
    const WingMotion motion(cfg.angles, cfg.body, cfg.insect.body.hinge_right_m);
    AeroOptions opt = cfg.aero;
    opt.magnus = true;
    EXPECT_EQ(time_loop_allocations(motion, cfg.insect.wing, opt, cfg.frequency_hz), 0);
  }
}

long long run_allocations(int steps_per_cycle, bool with_progress) {
  const Json spec{{"preset", "blowfly-lehmann"},
                  {"simulation", {{"steps_per_cycle", steps_per_cycle}}},
                  {"output", {{"time_series", false}, {"csv", false}}}};
  const RunConfig cfg = load_config(spec, ".");
  RunControl control;
  double last = -1;
  if (with_progress)
    control.progress = [&last](double fraction, const std::string &) { last = fraction; };
  AllocationCounter counter;
  const RunResult res = run_quasi_steady(cfg, control);
  const long long n = counter.stop();
  EXPECT_EQ(res.status, RunStatus::kSucceeded) << res.error;
  EXPECT_EQ(res.summary.value("steps_per_cycle", 0), steps_per_cycle);
  if (with_progress) {
    EXPECT_EQ(last, 1.0);
  }
  return n;
}

// Allowed difference between the counts (the loop itself must add nothing per step).
constexpr long long kSlack = 4;

TEST(NoAlloc, RunQuasiSteadyAllocationsIndependentOfSteps) {
  run_allocations(200, false); // warm-up: first-use statics (schema, presets, locale)
  const long long n200 = run_allocations(200, false);
  const long long n2000 = run_allocations(2000, false);
  RecordProperty("allocations_200_steps", std::to_string(n200));
  RecordProperty("allocations_2000_steps", std::to_string(n2000));
  EXPECT_LE(std::llabs(n2000 - n200), kSlack)
      << "200 steps: " << n200 << " allocations, 2000 steps: " << n2000;
  EXPECT_LT(n200, 2000) << "run_quasi_steady allocated " << n200 << " times for 200 steps";
}

TEST(NoAlloc, RunQuasiSteadyWithProgressIndependentOfSteps) {
  // progress is reported about 100 times per run whatever the step count
  run_allocations(200, true);
  const long long n200 = run_allocations(200, true);
  const long long n2000 = run_allocations(2000, true);
  EXPECT_LE(std::llabs(n2000 - n200), kSlack)
      << "200 steps: " << n200 << " allocations, 2000 steps: " << n2000;
}

} // namespace
} // namespace wb
