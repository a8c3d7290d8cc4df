// /control runs: seed 003's closed-loop pitch model (flight/pitch_control, docs/CONTROL.md).
#include "flight/passive_coefficients.hpp"
#include "flight/pitch_control.hpp"
#include "study/analysis_json.hpp"
#include "study/cycle_series.hpp"
#include "study/flight_run.hpp"

#include <chrono>

namespace wb {

namespace {

Json pitch_modes_json(const PitchEigen &e) {
  Json out = Json::array();
  static const char *states[4] = {"x", "xdot", "theta", "thetadot"};
  for (const PitchMode &m : e.modes) {
    Json v = Json::object(), vp = Json::object();
    for (int k = 0; k < 4; ++k) {
      v[states[k]] = complex_json(m.eigenvector(k));
      vp[states[k]] = complex_json(m.eigenvector_plus(k));
    }
    auto num = [](Real x) { return std::isfinite(x) ? Json(x) : Json(nullptr); };
    out.push_back({{"kind", pitch_mode_kind_name(m.kind)},
                   {"eigenvalue_per_s", complex_json(m.eigenvalue_1_s)},
                   {"eigenvalue_plus", complex_json(m.eigenvalue_plus)},
                   {"conjugate_pair", m.conjugate_pair},
                   {"time_to_half_s", num(m.time_to_half_s)},
                   {"time_to_double_s", num(m.time_to_double_s)},
                   {"period_s", num(m.period_s)},
                   {"period_cycles", num(m.period_wingbeats)},
                   {"eigenvector", v},
                   {"eigenvector_plus", vp}});
  }
  return out;
}

Json matrix4(const Eigen::Matrix4d &A) {
  Json rows = Json::array();
  for (int i = 0; i < 4; ++i)
    rows.push_back({A(i, 0), A(i, 1), A(i, 2), A(i, 3)});
  return rows;
}

Json model_json(const PitchModel &m, const PitchScales &s) {
  auto both = [&](Real si, GainKind k, const char *unit) {
    return Json{{"value", si}, {"unit", unit}, {"plus", gain_to_plus(si, k, s)}};
  };
  return {
      {"body_mass_kg", m.m_b_kg},
      {"pitch_inertia_kg_m2", m.Iyy_kg_m2},
      {"hover_pitch_deg", m.theta_h_rad * kRadToDeg},
      {"frequency_hz", m.n_hz},
      {"X_xdot", both(m.X_xdot_N_s_m, GainKind::kForcePerVelocity, "N s/m")},
      {"K_xdot_theta", both(m.K_xdot_theta_N_s, GainKind::kTorquePerVelocity, "N s")},
      {"M_thetadot", both(m.M_thetadot_N_m_s, GainKind::kTorquePerAngularVelocity, "N m s/rad")},
      {"K_xdot", both(m.K_xdot(), GainKind::kForcePerVelocity, "N s/m")},
      {"K_thetadot", both(m.K_thetadot(), GainKind::kTorquePerAngularVelocity, "N m s/rad")},
      {"K_theta", both(m.K_theta_N_m, GainKind::kTorquePerAngle, "N m/rad")},
      {"K_xdot_active", both(m.K_xdot_a_N_s_m, GainKind::kForcePerVelocity, "N s/m")},
      {"K_thetadot_active",
       both(m.K_thetadot_a_N_m_s, GainKind::kTorquePerAngularVelocity, "N m s/rad")},
      {"scales",
       {{"velocity_m_s", s.velocity_m_s()},
        {"force_N", s.force_N()},
        {"torque_N_m", s.torque_N_m()},
        {"stroke_amplitude_deg", s.stroke_amplitude_rad * kRadToDeg},
        {"mean_chord_m", s.chord_m},
        {"wing_length_m", s.wing_length_m},
        {"r2_hat", s.r2_hat},
        {"air_density_kg_m3", s.fluid_density_kg_m3}}}};
}

void eigen_summary(Json &s, const std::string &p, const PitchEigen &e) {
  for (std::size_t k = 0; k < e.modes.size(); ++k) {
    const std::string m = p + "mode" + std::to_string(k + 1) + "_";
    s[m + "real_per_s"] = e.modes[k].eigenvalue_1_s.real();
    s[m + "imag_per_s"] = e.modes[k].eigenvalue_1_s.imag();
  }
  s[p + "max_real_per_s"] = e.max_real_1_s;
  s[p + "stable"] = e.stable ? 1 : 0;
}

TimeSeries response_series(const DelayedResponse &r, Real theta_h) {
  TimeSeries ts;
  const std::size_t n = r.t_s.size();
  const std::size_t t = add_column(ts, "t_s", "s", n), x = add_column(ts, "x_m", "m", n),
                    xd = add_column(ts, "xdot_m_s", "m/s", n),
                    th = add_column(ts, "theta_deg", "deg", n),
                    dth = add_column(ts, "pitch_error_deg", "deg", n),
                    thd = add_column(ts, "thetadot_deg_s", "deg/s", n);
  for (std::size_t k = 0; k < n; ++k) {
    ts.columns[t][k] = r.t_s[k];
    ts.columns[x][k] = r.x_m[k];
    ts.columns[xd][k] = r.xdot_m_s[k];
    ts.columns[th][k] = r.theta_rad[k] * kRadToDeg;
    ts.columns[dth][k] = (r.theta_rad[k] - theta_h) * kRadToDeg;
    ts.columns[thd][k] = r.thetadot_rad_s[k] * kRadToDeg;
  }
  return ts;
}

Json grid_json(const std::vector<Real> &v, std::size_t rows, std::size_t cols) {
  Json g = Json::array();
  for (std::size_t i = 0; i < rows; ++i) {
    Json r = Json::array();
    for (std::size_t j = 0; j < cols; ++j) {
      const Real x = v[i * cols + j];
      r.push_back(std::isfinite(x) ? Json(x) : Json(nullptr));
    }
    g.push_back(r);
  }
  return g;
}

TimeSeries sweep_table(const std::vector<PassiveSweepPoint> &pts, const std::string &param,
                       const std::string &unit) {
  TimeSeries t;
  const std::size_t n = pts.size();
  const std::size_t p = add_column(t, param, unit, n),
                    fx = add_column(t, "horizontal_force_N", "N", n),
                    fz = add_column(t, "vertical_force_N", "N", n),
                    m = add_column(t, "pitch_moment_Nm", "N m", n);
  for (std::size_t k = 0; k < n; ++k) {
    t.columns[p][k] = pts[k].parameter;
    t.columns[fx][k] = pts[k].horizontal_force_N;
    t.columns[fz][k] = pts[k].vertical_force_N;
    t.columns[m][k] = pts[k].pitch_moment_Nm;
  }
  return t;
}

} // namespace

RunResult run_control(const RunConfig &cfg, const RunControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  const ControlConfig &cc = cfg.control;
  using A = ControlConfig::Analysis;
  RunResult res;
  Json s = Json::object(), an = Json::object();
  an["kind"] = cc.analysis == A::kLinear            ? "linear"
               : cc.analysis == A::kDelayMap        ? "delay_map"
               : cc.analysis == A::kDelayedResponse ? "delayed_response"
               : cc.analysis == A::kFit             ? "fit"
                                                    : "passive";
  PitchModel m = cc.model;
  const PitchScales &sc = cc.scales;
  auto report = [&](double f, const std::string &msg) {
    if (control.progress)
      control.progress(f, msg);
  };

  // passive coefficients measured on the quasi-steady model (seed 003 Figs. 9-10)
  if (cc.passive_measured) {
    report(0, "passive coefficients");
    FlightSetup setup = flight_setup(cfg);
    CycleAverager avg(setup, cc.samples_per_cycle);
    const PassiveCoefficients pc = measure_passive_coefficients(
        avg, avg.base_controls(), cc.advance_ratios, cc.pitch_rates_deg_per_stroke, cc.psi_add_deg);
    res.element_evaluations += avg.element_evaluations();
    if (!pc.finite) {
      res.status = RunStatus::kFailed;
      res.error = "passive coefficients: the cycle-averaged loads are not finite";
      return res;
    }
    m.X_xdot_N_s_m = pc.X_xdot_N_s_per_m;
    m.K_xdot_theta_N_s = pc.K_xdot_theta_N_s;
    m.M_thetadot_N_m_s = pc.M_thetadot_N_m_s_per_rad;
    res.tables["passive_advance_ratio"] = sweep_table(pc.advance, "advance_ratio", "-");
    res.tables["passive_pitch_rate"] =
        sweep_table(pc.pitch_rate, "pitch_rate_deg_per_stroke", "deg/stroke");
    res.tables["passive_psi_add"] = sweep_table(pc.psi_add, "psi_add_deg", "deg");
    s["X_xdot_N_s_per_m"] = pc.X_xdot_N_s_per_m;
    s["K_xdot_theta_N_s"] = pc.K_xdot_theta_N_s;
    s["M_thetadot_N_m_s_per_rad"] = pc.M_thetadot_N_m_s_per_rad;
    s["X_xdot_plus"] = gain_to_plus(pc.X_xdot_N_s_per_m, GainKind::kForcePerVelocity, sc);
    s["K_xdot_theta_plus"] = gain_to_plus(pc.K_xdot_theta_N_s, GainKind::kTorquePerVelocity, sc);
    s["M_thetadot_plus"] =
        gain_to_plus(pc.M_thetadot_N_m_s_per_rad, GainKind::kTorquePerAngularVelocity, sc);
    s["pitch_moment_per_psi_add_N_m_per_rad"] = pc.pitch_moment_per_psi_add_Nm_per_rad;
    s["horizontal_force_per_psi_add_N_per_rad"] = pc.horizontal_force_per_psi_add_N_per_rad;
  }
  // active parts from the totals (seed 003 eqs. 15-16)
  if (cc.gains_are_totals) {
    m.K_xdot_a_N_s_m = cc.total_K_xdot_N_s_m - m.X_xdot_N_s_m;
    m.K_thetadot_a_N_m_s = cc.total_K_thetadot_N_m_s - m.M_thetadot_N_m_s;
  } else {
    m.K_xdot_a_N_s_m = cc.total_K_xdot_N_s_m;
    m.K_thetadot_a_N_m_s = cc.total_K_thetadot_N_m_s;
  }
  an["model"] = model_json(m, sc);
  if (cc.analysis == A::kPassive) {
    res.analysis = std::move(an);
    return finish_run(res, std::move(s), t0, control);
  }

  // the fit first: the modes below are then those of the fitted gains
  if (cc.analysis == A::kFit) {
    report(0.2, "fit");
    GainFitOptions o;
    o.tau_theta_wingbeats = cc.tau_theta_cycles;
    o.tau_thetadot_wingbeats = cc.tau_thetadot_cycles;
    const GainFit fit = fit_pitch_gains(m, cc.trajectory, o);
    if (!fit.ok) {
      res.status = RunStatus::kFailed;
      res.error = "fit: " + fit.reason;
      return res;
    }
    static const char *names[3] = {"K_xdot", "K_thetadot_active", "K_theta"};
    static const char *units[3] = {"N s/m", "N m s/rad", "N m/rad"};
    static const GainKind kinds[3] = {GainKind::kForcePerVelocity,
                                      GainKind::kTorquePerAngularVelocity,
                                      GainKind::kTorquePerAngle};
    Json g = Json::object();
    for (int i = 0; i < 3; ++i) {
      const Real hw = fit.ci95_half_width(i);
      g[names[i]] = {{"value", fit.gains(i)},
                     {"unit", units[i]},
                     {"ci95_half_width", std::isfinite(hw) ? Json(hw) : Json(nullptr)},
                     {"plus", gain_to_plus(fit.gains(i), kinds[i], sc)}};
      s[std::string(names[i]) + "_fit"] = fit.gains(i);
      if (std::isfinite(hw))
        s[std::string(names[i]) + "_ci95_half_width"] = hw;
      s[std::string(names[i]) + "_fit_plus"] = gain_to_plus(fit.gains(i), kinds[i], sc);
    }
    an["fit"] = {
        {"gains", g},
        {"initial_state",
         {fit.initial_state(0), fit.initial_state(1), fit.initial_state(2), fit.initial_state(3)}},
        {"rms_x_m", fit.rms_x_m},
        {"rms_theta_rad", fit.rms_theta_rad},
        {"iterations", fit.lm.iterations},
        {"samples", cc.trajectory.size()},
        {"method", "output error, Levenberg-Marquardt; 95 % intervals from s^2 (J^T J)^-1 "
                   "and Student t (nlinfit / nlparci, seed 003 Table 3)"}};
    s["fit_rms_x_m"] = fit.rms_x_m;
    s["fit_rms_theta_deg"] = fit.rms_theta_rad * kRadToDeg;
    // data and the fitted model at the sample times
    std::vector<Real> xs, ths;
    simulate_samples(fit.model, cc.tau_theta_cycles, cc.tau_thetadot_cycles, fit.initial_state,
                     cc.trajectory.t_s, o.steps_per_wingbeat, xs, ths);
    TimeSeries &ts = res.series;
    const std::size_t n = cc.trajectory.size();
    const std::size_t ct = add_column(ts, "t_s", "s", n), cx = add_column(ts, "x_m", "m", n),
                      cth = add_column(ts, "theta_deg", "deg", n),
                      cfx = add_column(ts, "x_fit_m", "m", n),
                      cfth = add_column(ts, "theta_fit_deg", "deg", n);
    for (std::size_t k = 0; k < n; ++k) {
      ts.columns[ct][k] = cc.trajectory.t_s[k];
      ts.columns[cx][k] = cc.trajectory.x_m[k];
      ts.columns[cth][k] = cc.trajectory.theta_rad[k] * kRadToDeg;
      ts.columns[cfx][k] = k < xs.size() ? xs[k] : 0;
      ts.columns[cfth][k] = k < ths.size() ? ths[k] * kRadToDeg : 0;
    }
    res.series_note = "the measured trajectory and the fitted model at its sample times";
    m = fit.model;
    an["model"] = model_json(m, sc);
  }

  // linear analysis of eq. 20: closed and open loop, and the stability map (Fig. 12)
  report(0.1, "eigen-analysis");
  const PitchEigen closed = analyse_pitch_modes(m, sc);
  const PitchEigen open = analyse_pitch_modes(m.open_loop(), sc);
  an["A"] = matrix4(system_matrix(m));
  an["state"] = {"x_m", "xdot_m_s", "theta_rad", "thetadot_rad_s"};
  an["closed_loop_modes"] = pitch_modes_json(closed);
  an["open_loop_modes"] = pitch_modes_json(open);
  eigen_summary(s, "closed_loop_", closed);
  eigen_summary(s, "open_loop_", open);
  if (cc.analysis == A::kLinear) {
    const StabilityMap map = stability_map(m, sc, cc.map_K_theta_plus, cc.map_K_thetadot_plus);
    an["stability_map"] = {
        {"rows", "K_theta_plus"},
        {"columns", "K_thetadot_plus"},
        {"K_theta_plus", map.K_theta_plus},
        {"K_thetadot_plus", map.K_thetadot_plus},
        {"max_real_per_s",
         grid_json(map.max_real_1_s, map.K_theta_plus.size(), map.K_thetadot_plus.size())},
        {"note", "largest real part of the eigenvalues of eq. 20 without the structural zero "
                 "of dx; negative is stable"}};
    PitchModel no_p = m;
    no_p.K_theta_N_m = 0;
    s["min_stabilising_K_thetadot_plus_without_K_theta"] =
        min_stabilising_K_thetadot_plus(no_p, sc);
    s["most_stable_K_theta_plus"] = most_stable_K_theta_plus(m, sc);
  } else if (cc.analysis == A::kDelayMap) {
    report(0.2, "delay map");
    const DelayMap dm = delay_map(m, cc.delay_map);
    if (!dm.ok) {
      res.status = RunStatus::kFailed;
      res.error = "delay map: " + dm.reason;
      return res;
    }
    std::vector<Real> unstable(dm.unstable.begin(), dm.unstable.end());
    std::vector<Real> rms_deg(dm.rms_rad.size());
    for (std::size_t k = 0; k < rms_deg.size(); ++k)
      rms_deg[k] = dm.rms_rad[k] * kRadToDeg;
    an["delay_map"] = {
        {"rows", "tau_theta_cycles"},
        {"columns", "tau_thetadot_cycles"},
        {"tau_theta_cycles", dm.tau_theta_wingbeats},
        {"tau_thetadot_cycles", dm.tau_thetadot_wingbeats},
        {"rms_pitch_error_deg", grid_json(rms_deg, static_cast<std::size_t>(dm.rows()),
                                          static_cast<std::size_t>(dm.cols()))},
        {"unstable", grid_json(unstable, static_cast<std::size_t>(dm.rows()),
                               static_cast<std::size_t>(dm.cols()))},
        {"steps_per_cycle", dm.steps_per_wingbeat},
        {"cycles", cc.sim.duration_wingbeats}};
    const DelayTolerance tol = delay_tolerance(dm);
    s["delay_tolerance_tau_theta_cycles"] = tol.tau_theta_wingbeats;
    s["delay_tolerance_tau_thetadot_cycles"] = tol.tau_thetadot_wingbeats;
    std::size_t n_unstable = 0;
    for (unsigned char u : dm.unstable)
      n_unstable += u;
    s["delay_map_unstable_cells"] = static_cast<Real>(n_unstable);
    s["delay_map_cells"] = static_cast<Real>(dm.unstable.size());
    s["delay_map_rms_zero_delay_deg"] = dm.rms(0, 0) * kRadToDeg;
  } else if (cc.analysis == A::kDelayedResponse) {
    report(0.2, "delayed response");
    DelayedSimOptions o = cc.sim;
    o.record = true;
    const DelayedResponse r =
        simulate_delayed(m, cc.tau_theta_cycles, cc.tau_thetadot_cycles, cc.disturbance, o);
    if (!r.ok) {
      res.status = RunStatus::kFailed;
      res.error = "delayed response: " + r.reason;
      return res;
    }
    res.series = response_series(r, m.theta_h_rad);
    res.series_note = "seed 003 eqs. 21-22 from the disturbance, every step";
    s["rms_pitch_error_deg"] = r.rms_pitch_rad * kRadToDeg;
    s["unstable"] = r.unstable ? 1 : 0;
    if (r.unstable)
      s["unstable_time_cycles"] = r.unstable_time_wingbeats;
    s["tau_theta_cycles"] = cc.tau_theta_cycles;
    s["tau_thetadot_cycles"] = cc.tau_thetadot_cycles;
  }
  res.analysis = std::move(an);
  return finish_run(res, std::move(s), t0, control);
}

} // namespace wb
