// Flight dynamics (docs/PERFORMANCE.md "Flight dynamics"): hover trim plus the nine
// longitudinal derivatives and the eigen-analysis, against its own unit of work, one cycle
// average of the same insect at the same samples per cycle; and a free-flight wingbeat (RK4,
// four stages a step) against a cycle average at the same number of steps.
#include "flight/stability.hpp"
#include "flight/trim.hpp"
#include "study/flight_run.hpp"
#include "study/spec.hpp"

#include <benchmark/benchmark.h>

namespace {

using namespace wb;

FlightSetup setup_of(const char *preset) {
  return flight_setup(load_config({{"preset", preset}}, "."));
}

const char *preset_of(int i) { return i == 0 ? "fruitfly-flexible-hover" : "hawkmoth-hover-pitch"; }

// trim (amplitude, stroke plane, offset) + 9 longitudinal derivatives + A + eigen-analysis
void BM_HoverTrimStability(benchmark::State &state) {
  const FlightSetup s = setup_of(preset_of(static_cast<int>(state.range(0))));
  StabilityOptions o;
  o.step_study = {};
  o.lateral = false;
  o.controls = {};
  o.pole_locus_points = 2;
  long long averages = 0;
  for (auto _ : state) {
    CycleAverager avg(s, static_cast<int>(state.range(1)));
    const TrimResult t = trim(avg, {});
    const StabilityResult r = analyse_stability(avg, t.controls, o);
    benchmark::DoNotOptimize(r.modes_longitudinal.data());
    averages = avg.element_evaluations();
  }
  state.counters["element_evaluations"] = static_cast<double>(averages);
}
BENCHMARK(BM_HoverTrimStability)->Args({0, 1000})->Args({1, 1000})->Unit(benchmark::kMillisecond);

// the unit: one cycle average
void BM_CycleAverage(benchmark::State &state) {
  const FlightSetup s = setup_of(preset_of(static_cast<int>(state.range(0))));
  CycleAverager avg(s, static_cast<int>(state.range(1)));
  for (auto _ : state)
    benchmark::DoNotOptimize(
        avg.evaluate(avg.base_controls(), avg.reference_rates(s.body.body_angle_rad)));
}
BENCHMARK(BM_CycleAverage)->Args({0, 1000})->Args({1, 1000})->Unit(benchmark::kMillisecond);

// one wingbeat of free flight at 1000 RK4 steps
void BM_FreeFlightCycle(benchmark::State &state) {
  const FlightSetup s = setup_of("hawkmoth-hover-pitch");
  CycleAverager avg(s, 64);
  FreeFlightModel m(s.wing, avg.motion(avg.base_controls(), s.body), s.aero, s.mass, {});
  for (auto _ : state) {
    const FreeFlightResult r =
        integrate_free_flight(m, pitched_state(s.body.body_angle_rad), 0, s.frequency_hz, 1, 1000);
    benchmark::DoNotOptimize(r.trajectory.states.back());
  }
}
BENCHMARK(BM_FreeFlightCycle)->Unit(benchmark::kMillisecond);

} // namespace
