#include "study/run.hpp"
#include "study/flight_run.hpp"

#include "study/bending_run.hpp"
#include "study/cfd_run.hpp"
#include "study/chordwise_run.hpp"
#include "study/cycle_series.hpp"
#include "study/flexible_wing_run.hpp"
#include "study/hinge_run.hpp"

#include "energetics/power.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace wb {

const std::vector<Real> &TimeSeries::column(const std::string &name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name)
      return columns[i];
  throw std::out_of_range("no time-series column " + name);
}

namespace {

// Glauert's momentum theory for an actuator disc of area A with the induced flow along n:
// T = 2 rho A w sqrt(V_p^2 + (V_n + w)^2), V_n = V.n the free stream through the disc in the
// induced direction and V_p the rest (hover: w = sqrt(T / (2 rho A))). Solved by bisection.
Real glauert_induced_velocity_m_s(Real thrust, Real rho, Real area, const Vec3 &v_free,
                                  const Vec3 &n) {
  if (!(thrust > 0) || !(area > 0))
    return 0;
  const Real vn = v_free.dot(n), vp = (v_free - vn * n).norm();
  auto f = [&](Real w) { return 2 * rho * area * w * std::hypot(vp, vn + w) - thrust; };
  Real lo = 0, hi = std::sqrt(thrust / (2 * rho * area)) + std::abs(vn) + 1;
  while (f(hi) < 0)
    hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const Real mid = 0.5 * (lo + hi);
    (f(mid) < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

} // namespace

RunResult run_quasi_steady(const RunConfig &cfg, const RunControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult res;
  BladeElementModel bem[2] = {BladeElementModel(cfg.insect.wing, cfg.aero),
                              BladeElementModel(cfg.insect.wing, cfg.aero)};
  const int steps = cfg.sim.steps_per_cycle, cycles = cfg.sim.cycles;
  const Real T = 1.0 / cfg.frequency_hz, dt = T / steps;
  const long long total = static_cast<long long>(steps) * cycles;

  TimeSeries &ts = res.series;
  const std::size_t first = add_standard_columns(ts, static_cast<std::size_t>(steps));
  const Real R = cfg.insect.wing.length_m;
  const long long report_every = std::max<long long>(1, total / 100);

  // uniform induced velocity (momentum theory), iterated to agree with the mean force
  const bool induced_on = cfg.induced_velocity;
  const Real amp_rad = stroke_amplitude_rad(cfg);
  const Real disc_m2 =
      amp_rad * cfg.insect.wing.length_m * cfg.insect.wing.length_m; // 2 x 0.5 Phi R^2
  Vec3 induced = Vec3::Zero();
  int iteration = 0;
  auto time_loop = [&](const WingMotion &motion) -> bool {
    WingState ws[2];
    WingLoads ld[2];
    for (long long k = 0; k < total; ++k) {
      if (control.stop && control.stop->load(std::memory_order_relaxed)) {
        res.status = RunStatus::kCancelled;
        res.error = "cancelled at step " + std::to_string(k) + " of " + std::to_string(total);
        return false;
      }
      const Real t = static_cast<Real>(k) * dt;
      for (int side = 0; side < 2; ++side) {
        motion.state(t, static_cast<Side>(side), ws[side]);
        bem[side].evaluate(ws[side], ld[side]);
        if (!loads_finite(ld[side])) {
          res.status = RunStatus::kFailed;
          res.error = "non-finite force at t = " + std::to_string(t) + " s (step " +
                      std::to_string(k) + ", " + (side == 0 ? "right" : "left") + " wing)";
          return false;
        }
      }
      if (k >= total - steps)
        record_standard_row(ts, first, static_cast<std::size_t>(k - (total - steps)), ws, ld, R);
      if (control.progress && (k % report_every == 0))
        control.progress(
            1 - std::pow(0.5, iteration + static_cast<double>(k) / static_cast<double>(total)),
            (induced_on ? "induced-velocity iteration " + std::to_string(iteration + 1) + ", "
                        : std::string()) +
                "cycle " + std::to_string(k / steps + 1) + " of " + std::to_string(cycles));
    }
    return true;
  };
  const int max_iterations = induced_on ? kMaxInducedIterations : 1;
  bool converged = !induced_on;
  Real last_change = 0;
  for (; iteration < max_iterations; ++iteration) {
    BodyMotion body = cfg.body;
    body.wind_m_s += induced;
    const WingMotion motion(cfg.angles, body, cfg.insect.body.hinge_right_m);
    if (!time_loop(motion))
      return res;
    if (!induced_on)
      break;
    const Vec3 Fbar(mean_of(ts.column("force_x_N")), mean_of(ts.column("force_y_N")),
                    mean_of(ts.column("force_z_N")));
    const Real thrust = Fbar.norm();
    const Vec3 n = thrust > 0 ? Vec3(-Fbar / thrust) : Vec3(0, 0, -1);
    const Real w = glauert_induced_velocity_m_s(thrust, cfg.aero.air_density_kg_m3, disc_m2,
                                                cfg.body.wind_m_s - cfg.body.velocity_m_s, n);
    const Vec3 target = w * n;
    last_change = (target - induced).norm();
    if (last_change <= 1e-7 * std::max(w, 1e-9)) {
      converged = true;
      ++iteration;
      break;
    }
    induced += 0.7 * (target - induced); // under-relaxed fixed point
  }
  if (!converged) {
    res.status = RunStatus::kFailed;
    res.error = "induced velocity did not converge in " + std::to_string(max_iterations) +
                " iterations (last change " + std::to_string(last_change) + " m/s)";
    return res;
  }
  // every induced-velocity iteration re-runs all cycles
  res.element_evaluations =
      2 * total * static_cast<long long>(cfg.insect.wing.blades.size()) * std::max(1, iteration);

  Json s = standard_summary(cfg, ts, first, amp_rad);
  s["cycles"] = cycles;
  s["induced_velocity_m_s"] = induced.norm();
  s["induced_velocity_x_m_s"] = induced.x();
  s["induced_velocity_y_m_s"] = induced.y();
  s["induced_velocity_z_m_s"] = induced.z();
  s["induced_velocity_iterations"] = induced_on ? iteration : 0;
  return finish_run(res, std::move(s), t0, control);
}

WorkEstimate estimate_work(const RunConfig &cfg) {
  const double per_cycle =
      2.0 * static_cast<double>(cfg.insect.wing.blades.size()) * cfg.sim.steps_per_cycle;
  WorkEstimate w;
  if (cfg.cfd.enabled) {
    w.pass = w.total = estimate_cfd(cfg.cfd).cell_steps / kCellStepsPerWork;
    return w;
  }
  if (cfg.flexible_wing.enabled) {
    w.pass = w.total = estimate_flexible_wing(cfg.flexible_wing).cell_steps / kCellStepsPerWork;
    return w;
  }
  const double per_average =
      2.0 * static_cast<double>(cfg.insect.wing.blades.size()) *
      (cfg.flight.enabled ? cfg.flight.samples_per_cycle : cfg.control.samples_per_cycle);
  if (cfg.flight.enabled) {
    // trim: (2 x controls + 1) averages per iteration; stability: 12 per step fraction (the
    // step study's and the nominal) and 2 per control of B; free flight: 4 RK4 stages a step
    const FlightConfig &fc = cfg.flight;
    const double controls =
        fc.trim.variables.empty() ? 3.0 : static_cast<double>(fc.trim.variables.size());
    const double trim = fc.trim_first ? (2 * controls + 1) * (fc.trim.max_iterations + 1) : 0;
    const double typical_trim = fc.trim_first ? (2 * controls + 1) * 8 : 0;
    double rest = 0;
    if (fc.analysis == FlightConfig::Analysis::kStability)
      rest = per_average * (12.0 * (1 + static_cast<double>(fc.stability.step_study.size())) +
                            2.0 * static_cast<double>(fc.stability.controls.size()));
    else if (fc.analysis == FlightConfig::Analysis::kFreeFlight)
      rest = 4 * per_cycle * fc.cycles;
    w.pass = per_average * typical_trim + rest;
    w.total = per_average * trim + rest;
  } else if (cfg.control.enabled) {
    const ControlConfig &cc = cfg.control;
    w.pass = w.total =
        cc.passive_measured
            ? per_average *
                  static_cast<double>(cc.advance_ratios.size() +
                                      cc.pitch_rates_deg_per_stroke.size() + cc.psi_add_deg.size())
            : 0;
  } else if (cfg.chordwise.enabled) {
    w.pass = w.total = per_cycle * cfg.chordwise.max_cycles;
  } else if (cfg.hinge.enabled) {
    // cycles until periodic (at most max_cycles), the disturbed cycles, and tight coupling's
    // aerodynamic evaluations per step (about 3, at most max_iterations)
    const double cycles =
        cfg.hinge.max_cycles + (cfg.disturbance.enabled ? cfg.disturbance.cycles : 0);
    w.pass = per_cycle * cycles;
    w.total = w.pass * (cfg.hinge.options.coupling == HingeOptions::Coupling::kTight ? 4 : 1);
  } else {
    w.pass = per_cycle * cfg.sim.cycles;
    w.total = w.pass * (cfg.induced_velocity ? kMaxInducedIterations : 1);
  }
  return w;
}

RunResult run_spec(const RunConfig &cfg, const RunControl &control) {
  if (cfg.cfd.enabled)
    return run_cfd(cfg, control);
  if (cfg.flexible_wing.enabled)
    return run_flexible_wing(cfg, control);
  if (cfg.flight.enabled)
    return run_flight(cfg, control);
  if (cfg.control.enabled)
    return run_control(cfg, control);
  if (cfg.hinge.enabled)
    return run_feathering_hinge(cfg, control);
  if (cfg.bending.enabled)
    return run_spanwise_bending(cfg, control);
  if (cfg.chordwise.enabled)
    return run_chordwise(cfg, control);
  return run_quasi_steady(cfg, control);
}

} // namespace wb
