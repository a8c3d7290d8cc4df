#pragma once
// The quasi-steady pipeline: run spec -> time loop over both wings -> cycle means,
// energetics, time series. One call, no allocation inside the time loop (all buffers are
// sized before it), progress reported and the stop flag checked every step.
#include "study/spec.hpp"
#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace wb {

// the induced-velocity iteration re-runs the cycles at most this often (study/run.cpp)
inline constexpr int kMaxInducedIterations = 200;

struct RunControl {
  std::function<void(double fraction, const std::string &message)> progress; // may be empty
  const std::atomic<bool> *stop = nullptr; // set to true to cancel; the run ends kCancelled
};

enum class RunStatus { kSucceeded, kFailed, kCancelled };

struct TimeSeries {
  std::vector<std::string> names, units;  // one per column
  std::vector<std::vector<Real>> columns; // last cycle, steps_per_cycle rows each
  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  const std::vector<Real> &column(const std::string &name) const;
};

struct RunResult {
  RunStatus status = RunStatus::kSucceeded;
  std::string error; // reason when failed or cancelled
  Json summary;      // cycle-averaged values, SI, unit in every key
  TimeSeries series; // last cycle
  double wall_time_s = 0;
  long long element_evaluations = 0; // blade-element evaluations (both wings, all steps)
};

RunResult run_quasi_steady(const RunConfig &cfg, const RunControl &control = {});

} // namespace wb
