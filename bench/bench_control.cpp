// Performance of the closed-loop pitch control of seed 003 (engine/flight/pitch_control.hpp,
// docs/CONTROL.md). Linked into wb_bench (its main() is in bench_blade_element.cpp).
//
//   BM_ControlDelayMap      the 31 x 31 delay map of Fig. 14 (70 wingbeats per cell, RK4 at 30
//                           steps per wingbeat with the Hermite history), /0 /1 /2 = the
//                           seed's gain sets fitted at (0, 0), (1, 0.25), (2, 0.5) wingbeats
//                           (unstable cells stop at 90 deg, so the sets differ in work)
//   BM_ControlSimulate      one 70-wingbeat delayed response (the map's cell), set /2 at
//                           (1, 0.25) wingbeats
//   BM_ControlEigen         the eigen-analysis of eq. 20 (modes, '+' eigenvectors)
//   BM_ControlStabilityMap  the 41 x 41 (K_theta+, K_thetadot+) map of Fig. 12
//   BM_ControlFit           the output-error fit of three gains and the initial state to a
//                           0.3 s synthetic trajectory at 500 Hz with noise
// Counters: steps_per_second = RK4 steps of the DDE integrator per second.
#include "flight/pitch_control.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

namespace {

using namespace wb;

PitchModel gain_set(int k) {
  return delay_study_model(seed003_delay_gain_sets()[static_cast<std::size_t>(k)],
                           mean_moth_scales_seed003());
}

void BM_ControlDelayMap(benchmark::State &state) {
  const PitchModel m = gain_set(static_cast<int>(state.range(0)));
  long long steps = 0;
  for (auto _ : state) {
    const DelayMap map = delay_map(m);
    benchmark::DoNotOptimize(map.rms_rad.data());
    // stable cells run all 70 wingbeats (unstable ones stop at their 90 deg crossing)
    for (std::size_t c = 0; c < map.rms_rad.size(); ++c)
      steps += map.unstable[c] ? 0 : 70 * map.steps_per_wingbeat;
  }
  state.counters["stable_steps_per_second"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ControlDelayMap)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_ControlSimulate(benchmark::State &state) {
  const PitchModel m = gain_set(2);
  DelayedSimOptions o;
  o.record = false;
  for (auto _ : state) {
    const DelayedResponse r = simulate_delayed(m, 1, 0.25, {}, o);
    benchmark::DoNotOptimize(r.rms_pitch_rad);
  }
  state.counters["steps_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 70 * o.steps_per_wingbeat,
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ControlSimulate)->Unit(benchmark::kMicrosecond);

void BM_ControlEigen(benchmark::State &state) {
  const PitchModel m = mean_moth_seed003();
  const PitchScales s = mean_moth_scales_seed003();
  for (auto _ : state) {
    const PitchEigen e = analyse_pitch_modes(m, s);
    benchmark::DoNotOptimize(e.max_real_1_s);
  }
}
BENCHMARK(BM_ControlEigen);

void BM_ControlStabilityMap(benchmark::State &state) {
  const PitchModel m = mean_moth_seed003();
  const PitchScales s = mean_moth_scales_seed003();
  std::vector<double> kt(41), kd(41);
  for (int i = 0; i < 41; ++i) {
    kt[static_cast<std::size_t>(i)] = 0.1 * i;
    kd[static_cast<std::size_t>(i)] = 0.1 * i;
  }
  for (auto _ : state) {
    const StabilityMap map = stability_map(m, s, kt, kd);
    benchmark::DoNotOptimize(map.max_real_1_s.data());
  }
}
BENCHMARK(BM_ControlStabilityMap)->Unit(benchmark::kMicrosecond);

void BM_ControlFit(benchmark::State &state) {
  const PitchModel truth = mean_moth_seed003();
  const Eigen::Vector4d y0(0, 0.15, 60 * kDegToRad, -3.0);
  PitchTrajectory d;
  for (int i = 0; i <= 150; ++i)
    d.t_s.push_back(i / 500.0);
  (void)simulate_samples(truth, 0, 0, y0, d.t_s, 40, d.x_m, d.theta_rad);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < d.size(); ++i) {
    d.x_m[i] += 0.5e-3 * u(rng);
    d.theta_rad[i] += 1 * kDegToRad * u(rng);
  }
  PitchModel start = truth;
  start.K_theta_N_m *= 1.25;
  start.K_thetadot_a_N_m_s *= 0.8;
  for (auto _ : state) {
    const GainFit f = fit_pitch_gains(start, d);
    benchmark::DoNotOptimize(f.gains.data());
  }
}
BENCHMARK(BM_ControlFit)->Unit(benchmark::kMillisecond);

} // namespace
