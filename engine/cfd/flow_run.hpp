#pragma once
// Runs a FlowSolver over a time interval: adaptive time steps (suggest_dt(), never shortened:
// outputs are taken at the first step end at or after each output time, and the run ends at
// the first step end at or after its end), per-step diagnostics and body loads sampled into a
// history, progress by simulated time, a stop flag checked every step, and numerical failure (NaN,
// divergence) as a result with its reason and the last good time rather than an exception.
// Estimates the memory and run time before a run so that callers can refuse one above their limits.
#include "cfd/navier_stokes.hpp"

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace wb::cfd {

// cost of one cell and time step on one core for the time estimate: the slowest measured by
// bench/bench_cfd.cpp (99 ns at 1024^2; 66 at 512^2, 46 at 256^2; docs/PERFORMANCE.md "CFD"),
// so that a limit refuses rather than admits a run it cannot finish; each further thread adds
// kThreadGain of a core (measured 0.5 at 256^2, 1.0-1.3 at 512^2 and above)
inline constexpr Real kNsPerCellStep = 100;
inline constexpr Real kThreadGain = 0.8;

struct FlowEstimate {
  std::size_t bytes = 0; // solver memory [B]
  Real steps = 0;        // time steps to the end [-]
  Real cell_steps = 0;   // cells x steps [-]
  Real seconds = 0;      // wall time at kNsPerCellStep and kThreadGain [s]
};
// max_speed [m/s]: the fastest flow speed expected (free stream, wing speed, 1.5x for the
// flow around them); the time step follows the solver's own rule
template <int dim>
FlowEstimate estimate_flow(const FlowConfig<dim> &c, Real duration_s, Real max_speed_m_s);

template <int dim> struct FlowSample {
  Real t_s = 0;
  Real dt_s = 0;
  Real cfl = 0;
  Real max_divergence_1_s = 0;
  Real kinetic_energy_J = 0;
  std::vector<BodyLoads<dim>> loads;             // per body
  std::optional<VecD<dim>> control_volume_force; // when a control volume is set [N/m in 2D]
};

template <int dim> struct FlowRunOptions {
  Real duration_s = 0;
  // absolute times; on_output is called at the first step end at or after each, with the
  // requested time (the solver's time() is the actual one, within a step after it)
  std::vector<Real> output_times_s;
  std::function<void(const FlowSolver<dim> &, Real requested_time_s)> on_output;
  Real sample_interval_s = 0; // history every so many seconds; 0: every step
  // called before every step with the step's start time and dt (a structure updating a
  // deformable body, a free-flight coupling); may shorten nothing
  std::function<void(FlowSolver<dim> &, Real t, Real dt)> before_step;
  std::function<void(double fraction, const std::string &message)> progress; // may be empty
  const std::atomic<bool> *stop = nullptr;
  std::optional<Box<dim>> control_volume; // momentum balance box, measured every step
};

template <int dim> struct FlowRunResult {
  enum class Status { kOk, kFailed, kCancelled };
  Status status = Status::kOk;
  std::string reason; // why it failed, with the time
  Real last_good_time_s = 0;
  long steps = 0;
  Real max_cfl = 0, max_divergence_1_s = 0;
  std::vector<FlowSample<dim>> history;
};

template <int dim>
FlowRunResult<dim> run_flow(FlowSolver<dim> &solver, const FlowRunOptions<dim> &options);

extern template FlowEstimate estimate_flow<2>(const FlowConfig<2> &, Real, Real);
extern template FlowEstimate estimate_flow<3>(const FlowConfig<3> &, Real, Real);
extern template FlowRunResult<2> run_flow<2>(FlowSolver<2> &, const FlowRunOptions<2> &);
extern template FlowRunResult<3> run_flow<3>(FlowSolver<3> &, const FlowRunOptions<3> &);

} // namespace wb::cfd
