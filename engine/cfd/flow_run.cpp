#include "cfd/flow_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace wb::cfd {

template <int dim>
FlowEstimate estimate_flow(const FlowConfig<dim> &c, Real duration_s, Real max_speed_m_s) {
  FlowEstimate e;
  e.bytes = FlowSolver<dim>::estimate_bytes(c.cells, c.threads, c.incremental_pressure,
                                            c.vorticity_sponge && c.sponge_width_m > 0);
  Real dt = c.dt_max_s;
  const Real speed = std::max(max_speed_m_s, c.reference_speed_m_s);
  if (speed > 0)
    dt = std::min(dt, c.cfl * c.h_m / (dim * speed));
  dt = std::min(dt, c.viscous_number * c.h_m * c.h_m / (2 * dim * c.viscosity_m2_s));
  Real cells = 1;
  for (int d = 0; d < dim; ++d)
    cells *= c.cells[static_cast<std::size_t>(d)];
  e.steps = std::ceil(duration_s / dt);
  e.cell_steps = e.steps * cells;
  e.seconds =
      e.cell_steps * kNsPerCellStep * 1e-9 / (1 + kThreadGain * (std::max(1, c.threads) - 1));
  return e;
}

namespace {
std::string fmt(const char *f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}
} // namespace

template <int dim> FlowRunResult<dim> run_flow(FlowSolver<dim> &s, const FlowRunOptions<dim> &o) {
  using Status = typename FlowRunResult<dim>::Status;
  FlowRunResult<dim> r;
  const Real t0 = s.time(), t_end = t0 + o.duration_s;
  std::vector<Real> outputs;
  for (const Real t : o.output_times_s)
    if (t >= t0 - 1e-12 && t <= t_end + 1e-12)
      outputs.push_back(t);
  std::sort(outputs.begin(), outputs.end());
  std::size_t next_out = 0;
  const Real tiny = 1e-12 * std::max<Real>(1, std::abs(t_end));
  auto emit_outputs = [&] {
    while (next_out < outputs.size() && s.time() >= outputs[next_out] - tiny) {
      if (o.on_output)
        o.on_output(s, outputs[next_out]);
      ++next_out;
    }
  };
  emit_outputs();
  r.last_good_time_s = t0;
  Real next_sample = t0;
  int last_percent = -1;
  while (s.time() < t_end - tiny) {
    if (o.stop && o.stop->load()) {
      r.status = Status::kCancelled;
      r.reason = fmt("cancelled at t = %.6g s", s.time());
      return r;
    }
    // never a shortened step: a step much shorter than the one before books part of the
    // previous projection's leftover in the mask as force (docs/CFD.md "Forces"); outputs are
    // taken at the first step end at or after each output time, and the run ends at the first
    // step end at or after t_end
    const Real dt = s.suggest_dt();
    if (o.before_step)
      o.before_step(s, s.time(), dt);
    const Real t_before = s.time();
    const StepStatus st = s.step(dt);
    ++r.steps;
    const auto &d = s.diagnostics();
    if (st != StepStatus::kOk) {
      r.status = Status::kFailed;
      r.reason = st == StepStatus::kNonFinite
                     ? fmt("the flow became non-finite (NaN or infinite velocity) in the step "
                           "from t = %.6g s (dt %.3g s)",
                           t_before, dt)
                 : st == StepStatus::kInvalidStep
                     ? fmt("the time step at t = %.6g s is not positive and finite (dt %.3g s: "
                           "no speed and no viscosity bound it)",
                           t_before, dt)
                     : fmt("the flow diverged in the step from t = %.6g s: CFL number %.3g",
                           t_before, d.cfl);
      r.reason += fmt("; last good time %.6g s", r.last_good_time_s);
      return r;
    }
    r.last_good_time_s = s.time();
    r.max_cfl = std::max(r.max_cfl, d.cfl);
    r.max_divergence_1_s = std::max(r.max_divergence_1_s, d.max_divergence_1_s);
    std::optional<VecD<dim>> cv;
    if (o.control_volume)
      cv = s.control_volume_force(o.control_volume->lo, o.control_volume->hi);
    if (s.time() >= next_sample - tiny) {
      FlowSample<dim> smp;
      smp.t_s = s.time();
      smp.dt_s = dt;
      smp.cfl = d.cfl;
      smp.max_divergence_1_s = d.max_divergence_1_s;
      smp.kinetic_energy_J = d.kinetic_energy_J;
      smp.loads.reserve(s.body_count());
      for (std::size_t b = 0; b < s.body_count(); ++b)
        smp.loads.push_back(s.loads(b));
      smp.control_volume_force = cv;
      r.history.push_back(std::move(smp));
      next_sample = o.sample_interval_s > 0 ? next_sample + o.sample_interval_s : s.time();
      if (next_sample < s.time())
        next_sample = s.time();
    }
    emit_outputs();
    const double fraction = std::min(1.0, (s.time() - t0) / std::max(o.duration_s, tiny));
    const int percent = static_cast<int>(fraction * 100);
    if (o.progress && percent != last_percent) {
      last_percent = percent;
      o.progress(fraction, fmt("t = %.4g of %.4g s", s.time(), t_end) +
                               fmt(", CFL %.2f, max div %.1e 1/s", d.cfl, d.max_divergence_1_s));
    }
  }
  return r;
}

template FlowEstimate estimate_flow<2>(const FlowConfig<2> &, Real, Real);
template FlowEstimate estimate_flow<3>(const FlowConfig<3> &, Real, Real);
template FlowRunResult<2> run_flow<2>(FlowSolver<2> &, const FlowRunOptions<2> &);
template FlowRunResult<3> run_flow<3>(FlowSolver<3> &, const FlowRunOptions<3> &);

} // namespace wb::cfd
