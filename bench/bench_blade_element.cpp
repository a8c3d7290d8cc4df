// Performance of the quasi-steady blade-element engine (docs/PERFORMANCE.md).
//
//   BM_Wingbeat           one wingbeat, two wings, 20 blades x 200 steps: WingMotion::state +
//                         BladeElementModel::evaluate per wing and step, every term on
//                         (translational, rotational theory, added mass, Magnus, inertia),
//                         three-harmonic Fourier programs in phi, theta and eta
//   BM_ModelConstruction  diagnostic: set-up cost of one BladeElementModel
//   BM_BladeElementOnly   evaluate() on a fixed WingState, 20 / 100 / 400 blades
//   BM_Kinematics         WingMotion::state alone (same Fourier programs), one wing
//   BM_RunQuasiSteady     the full study pipeline (run_quasi_steady) on preset blowfly-lehmann:
//                         /0 as shipped (9 blades x 400 steps, time series on),
//                         /1 at 20 blades x 200 steps with the time series off
//   BM_HingeRun           the passive feathering hinge run to periodicity (run_spec) on preset
//                         hawkmoth-hinge (20 blades x 200 steps, 5-6 cycles): /0 loose
//                         coupling, /1 tight coupling, /2 hawkmoth-disturbance (periodic,
//                         then 10 disturbed cycles). Issue 5 target: < 50 ms on one core
//   BM_HingeRigidPeer     the rigid run of the same preset over the same number of cycles
//                         (the hinge's in-run peer: what the passive eta costs on top)
//   BM_NaiveBaseline      the same 20 x 200 workload with a textbook per-element Eigen
//                         implementation (translational force only), the in-run peer
//   BM_NaiveElementOnly   the naive element loop alone on the fixed state (peer of
//                         BM_BladeElementOnly/20)
//
// Counters: items_per_second = blade-element evaluations per second (one element of one wing
// at one time step); ns_per_element = CPU nanoseconds per such evaluation, kinematics and
// per-wing work included where the benchmark includes them. Before running, main() checks
// that the naive baseline reproduces the engine's translational loads (the ratio compares
// the same physics) and aborts otherwise.
#include "aero/blade_element.hpp"
#include "kinematics/angle_program.hpp"
#include "kinematics/wing_motion.hpp"
#include "model/wing.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <time.h>
#include <vector>

namespace {

using wb::Real;
using wb::Vec3;

constexpr int kBlades = 20;
constexpr int kSteps = 200;
constexpr Real kFrequency_hz = 150;

// blowfly-sized elliptic wing (seed 002 scale)
wb::Wing bench_wing(int blades) {
  return wb::elliptic_wing(8.42e-3, 2.9e-3, 0.286, 2.39e-7, blades);
}

// Canonical angles (kinematics/conventions.hpp), tau = 0 at the dorsal reversal:
// phi ~ -65 deg cos(2 pi tau) with a third harmonic (flattened), theta a figure-of-eight
// (second harmonic), eta ~ 90 - 45 sin(2 pi tau) (AoA about 45 deg mid-stroke) with a third
// harmonic that shortens the flip.
wb::WingAngles fourier_angles() {
  using wb::deg;
  wb::WingAngles a;
  a.phi = std::make_shared<wb::FourierProgram>(kFrequency_hz, deg(0),
                                               std::vector<Real>{deg(-65), 0, deg(-4)},
                                               std::vector<Real>{0, deg(2), 0});
  a.theta =
      std::make_shared<wb::FourierProgram>(kFrequency_hz, deg(2), std::vector<Real>{0, deg(6), 0},
                                           std::vector<Real>{deg(1), 0, deg(0.5)});
  a.eta = std::make_shared<wb::FourierProgram>(kFrequency_hz, deg(90),
                                               std::vector<Real>{deg(3), 0, deg(1)},
                                               std::vector<Real>{deg(-45), 0, deg(-9)});
  return a;
}

wb::BodyMotion bench_body() {
  wb::BodyMotion b;
  b.body_angle_rad = wb::deg(30);
  b.stroke_plane_body_rad = wb::deg(30); // R_GS = Ry(beta_b - chi): horizontal stroke plane
  b.velocity_m_s = Vec3(0.5, 0, 0);      // slow forward flight: nonzero hinge velocity
  return b;
}

const Vec3 kHingeRight(0, -1.5e-3, 0);

wb::AeroOptions all_terms() {
  wb::AeroOptions o;
  o.translational = true;
  o.rotational = wb::RotationalModel::kTheory;
  o.added_mass = true;
  o.magnus = true;
  o.inertia = true;
  return o;
}

// Thread CPU-time stopwatch around the timed loop (the clock Google Benchmark's CPU column
// and items_per_second use), for counters in plain nanoseconds: a rate counter with kInvert
// would be printed with a misleading "s" suffix by the console reporter. CPU time rather than
// wall time keeps the figure robust against preemption on a shared machine.
class Stopwatch {
public:
  Stopwatch() : t0_(now_ns()) {}
  double ns() const { return now_ns() - t0_; }

private:
  static double now_ns() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e9 + static_cast<double>(ts.tv_nsec);
  }
  double t0_;
};

// items_per_second: blade-element evaluations per second (framework timing);
// ns_per_element: CPU nanoseconds per evaluation over the timed loop (= 1e9 / items_per_second).
void set_element_counters(benchmark::State &state, const Stopwatch &sw,
                          long long elements_per_iteration) {
  const double ns = sw.ns();
  const auto n =
      static_cast<double>(state.iterations()) * static_cast<double>(elements_per_iteration);
  state.SetItemsProcessed(static_cast<int64_t>(n));
  state.counters["ns_per_element"] = n > 0 ? ns / n : 0.0;
}

// ---------------------------------------------------------------------------------------
// Naive textbook blade element (the baseline peer): array of structs, per element the full
// 3-vector position and velocity, normalised drag direction, lift direction by cross product
// and normalisation, angle of attack by atan2, translational force only, moment by cross
// product about the hinge.
struct NaiveLoads {
  Vec3 force = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
};

// noinline: a separate function, as in typical codes, and countable by callgrind
__attribute__((noinline)) void naive_blade_element(const wb::Wing &wing,
                                                   const wb::TranslationalCoefficients &k, Real rho,
                                                   const wb::WingState &s, NaiveLoads &out) {
  Vec3 F = Vec3::Zero(), M = Vec3::Zero();
  for (const wb::Blade &b : wing.blades) {
    const Vec3 rvec = b.r_m * s.e_s;                             // axis point relative to the hinge
    const Vec3 pos = s.hinge_pos + rvec;                         // and in the global frame
    const Vec3 vel = s.hinge_vel + s.omega.cross(rvec) - s.wind; // relative to the air
    const Vec3 vcn = vel - vel.dot(s.e_s) * s.e_s;               // drop the spanwise component
    const Real U = vcn.norm();
    if (!(U > 0))
      continue;
    const Vec3 eD = -vcn.normalized();
    Vec3 eL = s.e_s.cross(eD).normalized();
    const Real wc = vel.dot(s.e_c), wn = vel.dot(s.e_n);
    if (eL.dot(s.e_n) * wn > 0) // lift towards the pressure side
      eL = -eL;
    const Real alpha = std::atan2(std::abs(wn), std::abs(wc));
    const Real CL = k.lift(alpha), CD = k.drag(alpha);
    const Vec3 dF = 0.5 * rho * U * U * b.chord_m * b.dr_m * (CL * eL + CD * eD);
    const Vec3 cp = pos + (b.axis_over_chord - 0.25) * b.chord_m * s.e_c; // quarter chord
    F += dF;
    M += (cp - s.hinge_pos).cross(dF);
  }
  out.force = F;
  out.moment = M;
}

// ---------------------------------------------------------------------------------------

void BM_Wingbeat(benchmark::State &state) {
  const wb::Wing wing = bench_wing(kBlades);
  const wb::WingMotion motion(fourier_angles(), bench_body(), kHingeRight);
  wb::BladeElementModel bem[2] = {wb::BladeElementModel(wing, all_terms()),
                                  wb::BladeElementModel(wing, all_terms())};
  const Real dt = 1.0 / (kFrequency_hz * kSteps);
  wb::WingState ws;
  wb::WingLoads ld;
  const Stopwatch sw;
  for (auto _ : state) {
    Vec3 F = Vec3::Zero();
    Real P = 0;
    for (int k = 0; k < kSteps; ++k) {
      const Real t = static_cast<Real>(k) * dt;
      for (int side = 0; side < 2; ++side) {
        motion.state(t, static_cast<wb::Side>(side), ws);
        bem[side].evaluate(ws, ld);
        F += ld.f_aero + ld.f_inertial;
        P += ld.p_aero_W + ld.p_inertial_W;
      }
    }
    benchmark::DoNotOptimize(F);
    benchmark::DoNotOptimize(P);
  }
  set_element_counters(state, sw, 2LL * kSteps * kBlades);
  state.counters["wingbeats_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Wingbeat);

// Diagnostic for the engine: set-up cost of one BladeElementModel (run_quasi_steady builds two
// per run; the coefficient table is shared through coefficient_table()).
void BM_ModelConstruction(benchmark::State &state) {
  const wb::Wing wing = bench_wing(kBlades);
  const wb::AeroOptions opt = all_terms();
  for (auto _ : state) {
    wb::BladeElementModel bem(wing, opt);
    benchmark::DoNotOptimize(bem);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ModelConstruction)->Unit(benchmark::kMicrosecond);

void BM_BladeElementOnly(benchmark::State &state) {
  const int blades = static_cast<int>(state.range(0));
  const wb::Wing wing = bench_wing(blades);
  const wb::WingMotion motion(fourier_angles(), bench_body(), kHingeRight);
  wb::BladeElementModel bem(wing, all_terms());
  wb::WingState ws;
  motion.state(0.3 / kFrequency_hz, wb::Side::kRight, ws); // mid downstroke
  wb::WingLoads ld;
  const Stopwatch sw;
  for (auto _ : state) {
    bem.evaluate(ws, ld);
    benchmark::DoNotOptimize(ld);
    benchmark::ClobberMemory();
  }
  set_element_counters(state, sw, blades);
}
BENCHMARK(BM_BladeElementOnly)->Arg(20)->Arg(100)->Arg(400);

void BM_Kinematics(benchmark::State &state) {
  const wb::WingMotion motion(fourier_angles(), bench_body(), kHingeRight);
  const Real dt = 1.0 / (kFrequency_hz * kSteps);
  wb::WingState ws;
  int k = 0;
  const Stopwatch sw;
  for (auto _ : state) {
    motion.state(static_cast<Real>(k) * dt, static_cast<wb::Side>(k & 1), ws);
    benchmark::DoNotOptimize(ws);
    benchmark::ClobberMemory();
    k = (k + 1) % (2 * kSteps);
  }
  state.SetItemsProcessed(state.iterations());
  const double ns = sw.ns();
  state.counters["ns_per_state"] =
      state.iterations() > 0 ? ns / static_cast<double>(state.iterations()) : 0.0;
}
BENCHMARK(BM_Kinematics);

// arg 0: the preset as shipped; arg 1: the preset at 20 blades x 200 steps without time series
void BM_RunQuasiSteady(benchmark::State &state) {
  wb::Json spec{{"preset", "blowfly-lehmann"}};
  if (state.range(0) == 1)
    spec.merge_patch(wb::Json{{"simulation", {{"blades", kBlades}, {"steps_per_cycle", kSteps}}},
                              {"output", {{"time_series", false}, {"csv", false}}}});
  const wb::RunConfig cfg = wb::load_config(spec, ".");
  state.SetLabel(std::to_string(cfg.sim.blades) + " blades x " +
                 std::to_string(cfg.sim.steps_per_cycle) + " steps x " +
                 std::to_string(cfg.sim.cycles) + " cycles");
  long long elements = 0;
  const Stopwatch sw;
  for (auto _ : state) {
    wb::RunResult res = wb::run_quasi_steady(cfg);
    if (res.status != wb::RunStatus::kSucceeded) {
      state.SkipWithError(res.error.c_str());
      break;
    }
    elements = res.element_evaluations;
    benchmark::DoNotOptimize(res);
  }
  set_element_counters(state, sw, elements);
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RunQuasiSteady)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_HingeRun(benchmark::State &state) {
  wb::Json spec{{"preset", state.range(0) == 2 ? "hawkmoth-disturbance" : "hawkmoth-hinge"}};
  if (state.range(0) == 1)
    spec["hinge"] = {{"coupling", "tight"}};
  const wb::RunConfig cfg = wb::load_config(spec, ".");
  long long elements = 0;
  int cycles = 0;
  const Stopwatch sw;
  for (auto _ : state) {
    wb::RunResult res = wb::run_spec(cfg);
    if (res.status != wb::RunStatus::kSucceeded) {
      state.SkipWithError(res.error.c_str());
      break;
    }
    elements = res.element_evaluations;
    cycles = res.summary["hinge_cycles_to_periodic"].get<int>();
    benchmark::DoNotOptimize(res);
  }
  state.SetLabel(std::string(state.range(0) == 1 ? "tight" : "loose") + ", " +
                 std::to_string(cycles) + " cycles to periodic" +
                 (state.range(0) == 2 ? " + 10 disturbed" : ""));
  set_element_counters(state, sw, elements);
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HingeRun)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_HingeRigidPeer(benchmark::State &state) {
  // the cycles the loose hinge run takes to become periodic, measured once
  const wb::RunConfig hinge = wb::load_config({{"preset", "hawkmoth-hinge"}}, ".");
  const int cycles = wb::run_spec(hinge).summary["hinge_cycles_to_periodic"].get<int>();
  const wb::RunConfig cfg = wb::load_config(
      {{"preset", "hawkmoth-hinge"}, {"hinge", nullptr}, {"simulation", {{"cycles", cycles}}}},
      ".");
  long long elements = 0;
  const Stopwatch sw;
  for (auto _ : state) {
    wb::RunResult res = wb::run_spec(cfg);
    elements = res.element_evaluations;
    benchmark::DoNotOptimize(res);
  }
  state.SetLabel("rigid, " + std::to_string(cycles) + " cycles");
  set_element_counters(state, sw, elements);
}
BENCHMARK(BM_HingeRigidPeer)->Unit(benchmark::kMillisecond);

void BM_NaiveBaseline(benchmark::State &state) {
  const wb::Wing wing = bench_wing(kBlades);
  const wb::WingMotion motion(fourier_angles(), bench_body(), kHingeRight);
  const wb::AeroOptions opt = all_terms();
  const Real dt = 1.0 / (kFrequency_hz * kSteps);
  wb::WingState ws;
  NaiveLoads ld;
  const Stopwatch sw;
  for (auto _ : state) {
    Vec3 F = Vec3::Zero(), M = Vec3::Zero();
    for (int k = 0; k < kSteps; ++k) {
      const Real t = static_cast<Real>(k) * dt;
      for (int side = 0; side < 2; ++side) {
        motion.state(t, static_cast<wb::Side>(side), ws);
        naive_blade_element(wing, opt.coefficients, opt.air_density_kg_m3, ws, ld);
        F += ld.force;
        M += ld.moment;
      }
    }
    benchmark::DoNotOptimize(F);
    benchmark::DoNotOptimize(M);
  }
  set_element_counters(state, sw, 2LL * kSteps * kBlades);
  state.counters["wingbeats_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_NaiveBaseline);

void BM_NaiveElementOnly(benchmark::State &state) {
  const wb::Wing wing = bench_wing(kBlades);
  const wb::WingMotion motion(fourier_angles(), bench_body(), kHingeRight);
  const wb::AeroOptions opt = all_terms();
  wb::WingState ws;
  motion.state(0.3 / kFrequency_hz, wb::Side::kRight, ws);
  NaiveLoads ld;
  const Stopwatch sw;
  for (auto _ : state) {
    naive_blade_element(wing, opt.coefficients, opt.air_density_kg_m3, ws, ld);
    benchmark::DoNotOptimize(ld);
    benchmark::ClobberMemory();
  }
  set_element_counters(state, sw, kBlades);
}
BENCHMARK(BM_NaiveElementOnly);

// The baseline must compute the same translational force and moment as the engine with only
// the translational term on, or the ratio would compare different physics.
bool baseline_agrees() {
  const wb::Wing wing = bench_wing(kBlades);
  const wb::WingMotion motion(fourier_angles(), bench_body(), kHingeRight);
  wb::AeroOptions opt;
  opt.translational = true;
  opt.rotational = wb::RotationalModel::kOff;
  opt.added_mass = false;
  opt.magnus = false;
  opt.inertia = false;
  wb::BladeElementModel bem(wing, opt);
  wb::WingState ws;
  wb::WingLoads ld;
  NaiveLoads nl;
  double worst = 0;
  for (int k = 0; k < kSteps; ++k)
    for (int side = 0; side < 2; ++side) {
      motion.state(static_cast<Real>(k) / (kFrequency_hz * kSteps), static_cast<wb::Side>(side),
                   ws);
      bem.evaluate(ws, ld);
      naive_blade_element(wing, opt.coefficients, opt.air_density_kg_m3, ws, nl);
      const double fs = ld.f_trans.norm() + 1e-12, ms = ld.m_aero_hinge.norm() + 1e-15;
      worst = std::max(
          {worst, (nl.force - ld.f_trans).norm() / fs, (nl.moment - ld.m_aero_hinge).norm() / ms});
    }
  char buf[96];
  std::snprintf(buf, sizeof buf, "max relative difference %.2e over one wingbeat", worst);
  benchmark::AddCustomContext("naive_baseline_vs_engine", buf);
  if (worst > 1e-9) {
    std::fprintf(stderr, "naive baseline disagrees with the engine: %s\n", buf);
    return false;
  }
  return true;
}

} // namespace

int main(int argc, char **argv) {
  if (!baseline_agrees())
    return 1;
  benchmark::AddCustomContext("compiler", __VERSION__);
#ifdef NDEBUG
  benchmark::AddCustomContext("assertions", "off (NDEBUG)");
#else
  benchmark::AddCustomContext("assertions", "on");
#endif
  benchmark::AddCustomContext("workload", "2 wings x 20 blades x 200 steps per wingbeat");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
