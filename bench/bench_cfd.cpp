// The 2D Navier-Stokes step (engine/cfd) per cell and time step, on 256^2, 512^2 and 1024^2
// grids, one and two threads (docs/PERFORMANCE.md "CFD"). Baselines measured in the same run:
// the FFT Poisson solve alone (three per step) and a STREAM-like triad over the same number of
// doubles as one step's velocity fields, so the step reads as "so many Poisson solves" and
// "so many memory sweeps" on whatever machine runs it.
#include "cfd/navier_stokes.hpp"
#include "fsi/flexible_wing_flow.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using namespace wb;
using namespace wb::cfd;

// a cylinder (D = 1, 1/16 of the domain height) in a free stream with a sponge: the case the
// solver runs, mask and sponge lists included; Re = 100
FlowConfig<2> cylinder_box(int n, int threads) {
  FlowConfig<2> c;
  c.cells = {n, n};
  c.h_m = 16.0 / n;
  c.origin_m = VecD<2>(-5, -8);
  c.viscosity_m2_s = 0.01;
  c.far_field = [](Real) { return VecD<2>(1, 0); };
  c.sponge_width_m = 1.5;
  c.reference_speed_m_s = 1;
  c.threads = threads;
  return c;
}

// arguments: cells per side, threads, pressure increment (1, the default) or plain projection
// (0), velocity sponge (0, the default) or vorticity sponge (1)
void BM_CfdStep(benchmark::State &state) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const bool incremental = state.range(2) != 0;
  FlowConfig<2> config = cylinder_box(n, threads);
  config.incremental_pressure = incremental;
  config.vorticity_sponge = state.range(3) != 0;
  FlowSolver<2> s(config);
  Shape2 circle;
  circle.a = 0.5;
  RigidBody2 body(circle, fixed_motion(Eigen::Vector2d::Zero()));
  s.add_body(&body, false);
  const Real dt = s.suggest_dt();
  for (int k = 0; k < 3; ++k)
    s.step(dt);
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.step(dt));
    benchmark::ClobberMemory();
  }
  const double cells = static_cast<double>(n) * n;
  state.counters["ns_per_cell_step"] =
      benchmark::Counter(cells * static_cast<double>(state.iterations()) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["bytes_per_cell"] = static_cast<double>(FlowSolver<2>::estimate_bytes(
                                         {n, n}, threads, incremental, config.vorticity_sponge)) /
                                     cells;
  state.counters["threads"] = threads;
}
BENCHMARK(BM_CfdStep)
    ->ArgsProduct({{256, 512, 1024}, {1, 2}, {1}, {0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// the plain projection beside it: what the pressure increment's extra sweep costs; and the
// vorticity sponge: what its Poisson solve per step costs
BENCHMARK(BM_CfdStep)
    ->ArgsProduct({{512, 1024}, {1}, {0}, {0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_CfdStep)
    ->ArgsProduct({{512, 1024}, {1, 2}, {1}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_CfdPoisson(benchmark::State &state) {
  const int n = static_cast<int>(state.range(0)), threads = static_cast<int>(state.range(1));
  const Grid<2> g({n, n}, 1.0 / n, VecD<2>::Zero());
  PoissonFft<2> p(g, threads);
  std::vector<double> rhs(static_cast<std::size_t>(g.cells()));
  for (std::size_t k = 0; k < rhs.size(); ++k)
    rhs[k] = std::sin(0.001 * static_cast<double>(k));
  // the solve alone, as the step calls it (the step writes div u into rhs() inside its own
  // loop and reads phi from there); the fresh right-hand side is copied outside the timing
  for (auto _ : state) {
    state.PauseTiming();
    std::copy(rhs.begin(), rhs.end(), p.rhs());
    state.ResumeTiming();
    p.solve();
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_cell"] = benchmark::Counter(
      static_cast<double>(n) * n * static_cast<double>(state.iterations()) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CfdPoisson)
    ->ArgsProduct({{256, 512, 1024}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// a = b + s c over two velocity components' worth of doubles: one memory sweep of a step
void BM_TriadSweep(benchmark::State &state) {
  const auto n =
      static_cast<std::size_t>(state.range(0)) * static_cast<std::size_t>(state.range(0)) * 2;
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  for (auto _ : state) {
    for (std::size_t k = 0; k < n; ++k)
      a[k] = b[k] + 0.5 * c[k];
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.counters["ns_per_cell"] = benchmark::Counter(
      static_cast<double>(n / 2) * static_cast<double>(state.iterations()) * 1e-9,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TriadSweep)->Arg(256)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

// Seed 001's wing strip (fsi/flexible_wing_flow), one coupled time step at 16 and 32 cells per
// chord: flexible (beam, sub-iterations, checkpoints) against the rigid wing on the same grid
// and schedule, whose step is one flow step plus the chord's mask: the coupling's cost as a
// ratio measured in the same run. Warmed up for a quarter cycle from rest.
void BM_WingStep(benchmark::State &state) {
  FlexibleWingSetup s;
  s.cells_per_chord = static_cast<int>(state.range(0));
  s.flexible = state.range(1) != 0;
  if (!s.flexible)
    for (int k = 0; k < 32; ++k)
      s.pitch_schedule_rad.push_back(-0.9 * std::sin(2 * kPi * k / 32.0));
  FlexibleWingFlow w(s, FlapControls{});
  for (int k = 0; k < w.scales().steps_per_cycle / 4; ++k)
    w.step();
  const long long flow0 = w.work_flow_steps(), steps0 = w.work_steps();
  for (auto _ : state)
    benchmark::DoNotOptimize(w.step());
  const double cells = static_cast<double>(w.scales().cells_x) * w.scales().cells_y;
  state.counters["ns_per_cell_step"] =
      benchmark::Counter(cells * static_cast<double>(state.iterations()) * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["flow_steps_per_step"] =
      static_cast<double>(w.work_flow_steps() - flow0) /
      static_cast<double>(std::max(1LL, w.work_steps() - steps0));
  state.counters["cells"] = cells;
}
BENCHMARK(BM_WingStep)
    ->ArgsProduct({{16, 32}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

} // namespace
BENCHMARK_MAIN();
