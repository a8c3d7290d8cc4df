#pragma once
// The time-series columns, the per-step recorder and the cycle summary shared by every
// quasi-steady run kind (rigid, feathering hinge, disturbance, chordwise beam): one place
// decides what a column means and how a cycle mean is taken.
#include "study/run.hpp"

#include <chrono>
#include <vector>

namespace wb {

// Appends the standard columns (forces, moments, powers, angles; docs/API.md) to `ts`, each
// with `rows` zeros, and returns the index of the first.
std::size_t add_standard_columns(TimeSeries &ts, std::size_t rows);
// Appends one more column and returns its index.
std::size_t add_column(TimeSeries &ts, const std::string &name, const std::string &unit,
                       std::size_t rows);
// Fills row `row` of the standard columns (starting at column `first`) from the states and
// loads of both wings at one instant; R is the wing length [m].
void record_standard_row(TimeSeries &ts, std::size_t first, std::size_t row,
                         const WingState (&ws)[2], const WingLoads (&ld)[2], Real R);
// Peak-to-peak stroke angle of the phi program over one cycle (2000 samples) [rad].
Real stroke_amplitude_rad(const RunConfig &cfg);
// Cycle means and energetics of the standard columns over one recorded cycle (rows cover one
// period at uniform steps); amplitude_rad is the stroke amplitude (stroke disc Phi R^2).
Json standard_summary(const RunConfig &cfg, const TimeSeries &ts, std::size_t first,
                      Real amplitude_rad);
// kFailed with a reason when a number of the summary is not finite.
bool summary_finite(const Json &s, std::string &why);
// Cycle-to-cycle periodicity of sampled signals (the hinge's and the chordwise beam's runs):
// record each signal at each row of a cycle, then end_cycle() gives the largest change at any
// row from the previous cycle (infinity after the first cycle).
class PeriodicityCheck {
public:
  PeriodicityCheck(std::size_t signals, std::size_t rows)
      : now_(signals, std::vector<Real>(rows, 0.0)), prev_(now_) {}
  void record(std::size_t signal, std::size_t row, Real v) { now_[signal][row] = v; }
  Real end_cycle();
  int cycles() const { return cycles_; }

private:
  std::vector<std::vector<Real>> now_, prev_;
  int cycles_ = 0;
};

// The end of every run kind: the summary (the run fails when one of its numbers is not finite),
// the wall time since t0 and the final progress report. Returns res.
RunResult &finish_run(RunResult &res, Json summary, std::chrono::steady_clock::time_point t0,
                      const RunControl &control);

} // namespace wb
