#pragma once
// The quasi-steady pipeline: run spec -> time loop over both wings -> cycle means,
// energetics, time series. One call, no allocation inside the time loop (all buffers are
// sized before it), progress reported and the stop flag checked every step.
#include "study/spec.hpp"
#include <atomic>
#include <functional>
#include <map>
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

// a binary output of a run (the field files of a CFD run): written next to result.json by the
// command line, stored as an artifact by the service, listed in the result's "artifacts"
struct RunArtifact {
  std::string name;       // file name, [A-Za-z0-9_.-] only
  std::string media_type; // "application/octet-stream"
  std::string bytes;
};

struct RunResult {
  RunStatus status = RunStatus::kSucceeded;
  std::string error;       // reason when failed or cancelled
  Json summary;            // cycle-averaged values, SI, unit in every key
  TimeSeries series;       // last cycle (or what series_note says)
  std::string series_note; // what the rows of `series` are, when not the last cycle
  // further tables by name (the spanwise profiles of a bending analysis), same layout
  std::map<std::string, TimeSeries> tables;
  // structured results of the analyses (flight and control runs: matrices, modes, maps as
  // grids, fits); null for the other run kinds
  Json analysis;
  std::vector<RunArtifact> artifacts;
  double wall_time_s = 0;
  long long element_evaluations = 0; // blade-element evaluations (both wings, all steps)
};

// Blade-element evaluations a run may take (both wings, every step): `pass` is one pass over
// the cycles (the size a server limits), `total` the worst case with every repetition (the
// induced-velocity closure, the hinge's iterations and its cycles until periodic). A CFD run
// and a flexible-wing CFD run count one unit per kCellStepsPerWork cell steps
// (study/cfd_run.hpp, study/flexible_wing_run.hpp).
struct WorkEstimate {
  double pass = 0;
  double total = 0;
};
WorkEstimate estimate_work(const RunConfig &cfg);

// The rigid quasi-steady run: prescribed kinematics, sim.cycles cycles.
RunResult run_quasi_steady(const RunConfig &cfg, const RunControl &control = {});

// Any run spec: picks the pipeline the spec asks for (a CFD or flexible-wing CFD run, flight or
// control, a passive feathering hinge, an impulse disturbance, a bending analysis, or the rigid
// run) and runs it. The service and the command line
// call this.
RunResult run_spec(const RunConfig &cfg, const RunControl &control = {});

} // namespace wb
