// Per-run CPU costs of the service, without HTTP or the database (docs/PERFORMANCE.md):
// validating a submitted spec (what POST /v1/runs does on its HTTP thread) and executing a
// tiny run in a worker thread (what a worker does between claim and outcome).
#include "study/spec.hpp"
#include "workers/executor.hpp"

#include <benchmark/benchmark.h>

namespace {

const wb::Json kTiny = {{"preset", "blowfly-lehmann"},
                        {"simulation", {{"blades", 5}, {"steps_per_cycle", 80}}},
                        {"output", {{"time_series", false}, {"csv", false}}}};

void BM_SubmitValidation(benchmark::State &state) {
  for (auto _ : state) {
    wb::RunConfig cfg = wb::load_config(kTiny, "/nonexistent");
    benchmark::DoNotOptimize(cfg.spec);
  }
}
BENCHMARK(BM_SubmitValidation)->Unit(benchmark::kMicrosecond);

void BM_TinyRunInThread(benchmark::State &state) {
  wb::queue::Claim c;
  c.id = 1;
  c.attempt = 1;
  c.kind = "quasi_steady";
  c.resolved_json = wb::resolve_spec(kTiny).dump();
  c.time_limit_s = 60;
  for (auto _ : state) {
    wb::workers::RunContext ctx;
    wb::workers::Outcome o = wb::workers::run_in_thread(c, ctx);
    if (o.kind != wb::workers::Outcome::kSucceeded)
      state.SkipWithError(o.error_message.c_str());
    benchmark::DoNotOptimize(o.result_json);
  }
}
BENCHMARK(BM_TinyRunInThread)->Unit(benchmark::kMicrosecond);

} // namespace

BENCHMARK_MAIN();
