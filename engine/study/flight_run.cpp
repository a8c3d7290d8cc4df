#include "study/flight_run.hpp"

#include "core/rotation.hpp"
#include "flight/passive_coefficients.hpp"
#include "flight/pitch_control.hpp"
#include "study/analysis_json.hpp"
#include "study/cycle_series.hpp"

#include <chrono>

namespace wb {

namespace {

const Eigen::DiagonalMatrix<Real, 3> kFlip(1, -1, -1);

// eigenvalues as summary numbers: mode k of the plane, least stable first
void modes_summary(Json &s, const std::string &plane, const std::vector<Mode> &modes) {
  int unstable = 0;
  Real max_re = -1e300;
  for (std::size_t k = 0; k < modes.size(); ++k) {
    const std::string p = plane + "_mode" + std::to_string(k + 1) + "_";
    s[p + "real_per_s"] = modes[k].eigenvalue.real();
    s[p + "imag_per_s"] = modes[k].eigenvalue.imag();
    if (modes[k].kind == ModeKind::kDivergence || modes[k].kind == ModeKind::kUnstableOscillation)
      ++unstable;
    if (modes[k].kind != ModeKind::kNeutral)
      max_re = std::max(max_re, modes[k].eigenvalue.real());
  }
  s[plane + "_unstable_modes"] = unstable;
  s[plane + "_max_real_per_s"] = max_re;
}

const char *control_unit_name(Control c) {
  return c == Control::kStrokeAmplitude ? "stroke_amplitude_deg"
         : c == Control::kStrokeOffset  ? "stroke_offset_deg"
         : c == Control::kStrokePlane   ? "stroke_plane_deg"
         : c == Control::kBodyAngle     ? "body_angle_deg"
                                        : "rotation_offset_deg";
}

Json trim_json(const TrimResult &t) {
  Json controls = Json::object(), initial = Json::object();
  for (int i = 0; i < kControlCount; ++i) {
    controls[control_unit_name(static_cast<Control>(i))] = t.controls[i] * kRadToDeg;
    initial[control_unit_name(static_cast<Control>(i))] = t.initial[i] * kRadToDeg;
  }
  Json vars = Json::array();
  for (std::size_t i = 0; i < t.variables.size(); ++i)
    vars.push_back({{"name", to_string(t.variables[i].control)},
                    {"min_deg", t.variables[i].lower_rad * kRadToDeg},
                    {"max_deg", t.variables[i].upper_rad * kRadToDeg},
                    {"at_bound", static_cast<bool>(t.at_bound[i])}});
  return {{"trimmed", t.trimmed},
          {"reason", t.reason},
          {"controls", controls},
          {"initial", initial},
          {"variables", vars},
          {"residuals",
           {{"horizontal_force_over_weight", t.residuals(0)},
            {"vertical_force_minus_weight_over_weight", t.residuals(1)},
            {"pitch_moment_over_weight_wing_length", t.residuals(2)}}},
          {"iterations", t.iterations},
          {"cycle_averages", t.evaluations}};
}

void trim_summary(Json &s, const TrimResult &t, const FlightSetup &setup) {
  for (int i = 0; i < kControlCount; ++i)
    s[std::string("trim_") + control_unit_name(static_cast<Control>(i))] =
        t.controls[i] * kRadToDeg;
  s["trim_residual_horizontal"] = t.residuals(0);
  s["trim_residual_vertical"] = t.residuals(1);
  s["trim_residual_pitch"] = t.residuals(2);
  s["trim_iterations"] = t.iterations;
  s["trim_cycle_averages"] = t.evaluations;
  s["vertical_force_mean_N"] = t.loads.force_G_N.z();
  s["horizontal_force_mean_N"] = t.loads.force_G_N.x();
  s["pitch_moment_mean_N_m"] = t.loads.M;
  s["wing_weight_pitch_moment_N_m"] = t.loads.M_gravity;
  s["aero_power_mean_W"] = t.loads.aero_power_W;
  s["weight_N"] = setup.weight_N();
  s["total_mass_specific_aero_power_W_per_kg"] = t.loads.aero_power_W / setup.mass.total_mass_kg();
}

Json derivatives_json(const Derivatives9 &d, const Derivatives9 &nd, const char *const *names,
                      const char *const *units) {
  Json o = Json::object();
  for (int i = 0; i < 9; ++i)
    o[names[i]] = {{"value", d[i]}, {"unit", units[i]}, {"nondimensional", nd[i]}};
  return o;
}

void stability_summary(Json &s, const StabilityResult &r) {
  for (int i = 0; i < 9; ++i) {
    s[std::string(kLongitudinalDerivativeNames[i]) + "_" +
      unit_key(kLongitudinalDerivativeUnits[i])] = r.longitudinal[i];
    s[std::string(kLongitudinalDerivativeNames[i]) + "_plus"] = r.longitudinal_nondim[i];
  }
  if (!r.modes_lateral.empty())
    for (int i = 0; i < 9; ++i) {
      s[std::string(kLateralDerivativeNames[i]) + "_" + unit_key(kLateralDerivativeUnits[i])] =
          r.lateral[i];
      s[std::string(kLateralDerivativeNames[i]) + "_plus"] = r.lateral_nondim[i];
    }
  modes_summary(s, "longitudinal", r.modes_longitudinal);
  if (!r.modes_lateral.empty())
    modes_summary(s, "lateral", r.modes_lateral);
  s["reference_velocity_m_s"] = r.scales.velocity_m_s;
  s["total_mass_kg"] = r.mass_kg;
  s["pitch_inertia_kg_m2"] = r.inertia_kg_m2(1, 1);
}

Json stability_json(const StabilityResult &r, const std::vector<Control> &controls) {
  Json cn = Json::array();
  for (Control c : controls)
    cn.push_back(to_string(c));
  Json steps = Json::array();
  for (const auto &row : r.step_study) {
    Json lon = Json::object(), lat = Json::object();
    for (int i = 0; i < 9; ++i) {
      lon[kLongitudinalDerivativeNames[i]] = row.longitudinal[i];
      if (!r.modes_lateral.empty())
        lat[kLateralDerivativeNames[i]] = row.lateral[i];
    }
    steps.push_back({{"step_fraction", row.fraction}, {"longitudinal", lon}, {"lateral", lat}});
  }
  Json loci = Json::array();
  for (const auto &L : r.pole_loci) {
    Json ev = Json::array();
    for (const auto &row : L.eigenvalues) {
      Json e = Json::array();
      for (const auto &z : row)
        e.push_back(complex_json(z));
      ev.push_back(e);
    }
    loci.push_back(
        {{"derivative", L.derivative}, {"factors", L.factors}, {"eigenvalues_per_s", ev}});
  }
  Json inertia = matrix_json(r.inertia_kg_m2);
  Json out = {
      {"axes", "flight-dynamics body axes: x forward along the body, y right, z down; q > 0 "
               "nose up; moments about the body's centre of mass"},
      {"nondimensionalisation",
       "derivatives: force by rho U^2 R c, moment by rho U^2 R c^2, velocity by U = 2 Phi f R "
       "r2_hat, angular velocity by f (seed 003 p. 165); eigenvalues per wingbeat (lambda / f)"},
      {"reference",
       {{"velocity_m_s", r.scales.velocity_m_s},
        {"wing_length_m", r.scales.wing_length_m},
        {"mean_chord_m", r.scales.mean_chord_m},
        {"air_density_kg_m3", r.scales.air_density_kg_m3},
        {"frequency_hz", r.scales.frequency_hz},
        {"u0_m_s", r.reference.u},
        {"w0_m_s", r.reference.w},
        {"theta0_deg", r.controls[static_cast<int>(Control::kBodyAngle)] * kRadToDeg},
        {"mass_kg", r.mass_kg},
        {"inertia_kg_m2", inertia}}},
      {"longitudinal",
       {{"state", {"u_m_s", "w_m_s", "q_rad_s", "theta_rad"}},
        {"derivatives",
         derivatives_json(r.longitudinal, r.longitudinal_nondim, kLongitudinalDerivativeNames,
                          kLongitudinalDerivativeUnits)},
        {"A", matrix_json(r.A_longitudinal)},
        {"B",
         {{"controls", cn},
          {"unit", "state rate per rad of control"},
          {"matrix", matrix_json(r.B_longitudinal)}}},
        {"modes", modes_json(r.modes_longitudinal, {"u", "w", "q", "theta"})},
        {"pole_loci", loci}}},
      {"step_study", steps}};
  if (!r.modes_lateral.empty())
    out["lateral"] = {
        {"state", {"v_m_s", "p_rad_s", "r_rad_s", "phi_rad"}},
        {"derivatives", derivatives_json(r.lateral, r.lateral_nondim, kLateralDerivativeNames,
                                         kLateralDerivativeUnits)},
        {"A", matrix_json(r.A_lateral)},
        {"B",
         {{"controls", cn},
          {"unit", "state rate per rad of control"},
          {"matrix", matrix_json(r.B_lateral)}}},
        {"modes", modes_json(r.modes_lateral, {"v", "p", "r", "phi"})}};
  return out;
}

// the eigenvalues of every factor of every pole locus as one long table (plots, CSV)
TimeSeries pole_locus_table(const StabilityResult &r) {
  TimeSeries t;
  const std::size_t d = add_column(t, "derivative_index", "-", 0),
                    f = add_column(t, "factor", "-", 0), re = add_column(t, "real_per_s", "1/s", 0),
                    im = add_column(t, "imag_per_s", "1/s", 0);
  for (std::size_t i = 0; i < r.pole_loci.size(); ++i)
    for (std::size_t k = 0; k < r.pole_loci[i].factors.size(); ++k)
      for (const auto &z : r.pole_loci[i].eigenvalues[k]) {
        t.columns[d].push_back(static_cast<Real>(i));
        t.columns[f].push_back(r.pole_loci[i].factors[k]);
        t.columns[re].push_back(z.real());
        t.columns[im].push_back(z.imag());
      }
  return t;
}

bool stopped(const RunControl &c) { return c.stop && c.stop->load(); }

RunResult cancelled(RunResult &res) {
  res.status = RunStatus::kCancelled;
  res.error = "cancelled";
  return res;
}

void progress(const RunControl &c, double f, const std::string &m) {
  if (c.progress)
    c.progress(f, m);
}

} // namespace

FlightSetup flight_setup(const RunConfig &cfg) {
  FlightSetup s;
  s.wing = cfg.insect.wing;
  s.angles = cfg.angles;
  s.body = cfg.body;
  s.hinge_right_m = cfg.insect.body.hinge_right_m;
  s.aero = cfg.aero;
  s.frequency_hz = cfg.frequency_hz;
  const Body &b = cfg.insect.body;
  const Real mw = cfg.insect.wing.mass_kg();
  const Mat3 Ib = cfg.flight.enabled ? cfg.flight.body_inertia_kg_m2
                                     : body_inertia_from_pitch(b.mass_kg - 2 * mw, b.length_m,
                                                               b.pitch_inertia_kg_m2);
  s.mass = mass_properties(cfg.insect, Ib);
  return s;
}

RunResult run_flight(const RunConfig &cfg, const RunControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  const FlightConfig &fc = cfg.flight;
  RunResult res;
  const FlightSetup setup = flight_setup(cfg);
  CycleAverager avg(setup, fc.samples_per_cycle);
  Json s = Json::object(), an = Json::object();
  an["kind"] = fc.analysis == FlightConfig::Analysis::kTrim        ? "trim"
               : fc.analysis == FlightConfig::Analysis::kStability ? "stability"
                                                                   : "free_flight";
  ControlValues c = avg.base_controls();
  if (fc.trim_first) {
    progress(control, 0.0, "trim");
    const TrimResult t = trim(avg, fc.trim);
    an["trim"] = trim_json(t);
    if (!t.trimmed) {
      res.status = RunStatus::kFailed;
      res.error = "trim: " + t.reason;
      res.element_evaluations = avg.element_evaluations();
      return res;
    }
    trim_summary(s, t, setup);
    c = t.controls;
  } else {
    // untrimmed: how far the given kinematics are from equilibrium (the linearisation and the
    // release are about this state all the same)
    const Eigen::Vector3d r = trim_residuals(avg, c, nullptr);
    s["equilibrium_residual_horizontal"] = r(0);
    s["equilibrium_residual_vertical"] = r(1);
    s["equilibrium_residual_pitch"] = r(2);
  }
  if (stopped(control))
    return cancelled(res);

  if (fc.analysis == FlightConfig::Analysis::kStability) {
    progress(control, 0.3, "stability derivatives");
    const StabilityResult r = analyse_stability(avg, c, fc.stability);
    if (!r.finite) {
      res.status = RunStatus::kFailed;
      res.error = "stability: a derivative is not finite (the cycle-averaged loads are not)";
      return res;
    }
    stability_summary(s, r);
    an["stability"] = stability_json(r, fc.stability.controls);
    res.tables["pole_loci"] = pole_locus_table(r);
  } else if (fc.analysis == FlightConfig::Analysis::kFreeFlight) {
    progress(control, 0.1, "free flight");
    FlightOptions fo;
    fo.longitudinal = !fc.six_dof;
    fo.wind_m_s = setup.body.wind_m_s;
    BodyMotion body = setup.body;
    FreeFlightModel model(setup.wing, avg.motion(c, body), setup.aero, setup.mass, fo);
    const Real chi = c[static_cast<int>(Control::kBodyAngle)] + fc.pitch_perturbation_rad;
    const Mat3 R = rot_y(-chi);
    const BodyRates &p = fc.perturbation;
    const int steps = cfg.sim.steps_per_cycle;
    // on the flapping cycle: the release whose first-cycle means are the trimmed state's
    // (flight/rigid_body.hpp), then the perturbation on top
    FlightState target = pitched_state(chi - fc.pitch_perturbation_rad);
    target.velocity_m_s = setup.body.velocity_m_s;
    ReleaseMismatch mismatch;
    FlightState x0 = cycle_mean_release(model, target, 0, cfg.frequency_hz, steps, 4, &mismatch);
    x0.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(-fc.pitch_perturbation_rad, Vec3::UnitY())) *
                  x0.attitude;
    x0.velocity_m_s += R * (kFlip * Vec3(p.u, p.v, p.w));
    x0.omega_body_rad_s += kFlip * Vec3(p.p, p.q, p.r);
    s["free_flight_release_mismatch_velocity_m_s"] = mismatch.velocity_m_s;
    s["free_flight_release_mismatch_rate_rad_s"] = mismatch.rate_rad_s;
    s["free_flight_release_mismatch_attitude_rad"] = mismatch.attitude_rad;
    const FreeFlightResult fr =
        integrate_free_flight(model, x0, 0, cfg.frequency_hz, fc.cycles, steps, [&](double f) {
          progress(control, 0.1 + 0.9 * f, "free flight");
          return !stopped(control);
        });
    if (fr.stopped)
      return cancelled(res);
    if (!fr.ok && !fr.turned_over) {
      res.status = RunStatus::kFailed;
      res.error = "free flight: " + fr.reason;
      return res;
    }
    const FlightTrajectory &tr = fr.trajectory;
    // four RK4 stages and the recorded state, both wings, every blade (and the release's
    // four cycles)
    res.element_evaluations += static_cast<long long>(5 * tr.t_s.size() + 16 * steps) * 2 *
                               static_cast<long long>(setup.wing.blades.size());
    const std::size_t n = tr.t_s.size();
    TimeSeries &ts = res.series;
    const std::size_t ct = add_column(ts, "t_s", "s", n), cc = add_column(ts, "cycle", "cycle", n),
                      cx = add_column(ts, "x_m", "m", n), cz = add_column(ts, "z_m", "m", n),
                      cu = add_column(ts, "u_m_s", "m/s", n),
                      cw = add_column(ts, "w_m_s", "m/s", n),
                      cq = add_column(ts, "q_deg_s", "deg/s", n),
                      cth = add_column(ts, "theta_deg", "deg", n),
                      cfx = add_column(ts, "aero_force_x_N", "N", n),
                      cfz = add_column(ts, "aero_force_z_N", "N", n),
                      cm = add_column(ts, "aero_pitch_moment_Nm", "N m", n);
    std::size_t cy = 0, cv = 0, cp = 0, cr = 0, cphi = 0, cpsi = 0;
    if (fc.six_dof) {
      cy = add_column(ts, "y_m", "m", n);
      cv = add_column(ts, "v_m_s", "m/s", n);
      cp = add_column(ts, "p_deg_s", "deg/s", n);
      cr = add_column(ts, "r_deg_s", "deg/s", n);
      cphi = add_column(ts, "roll_deg", "deg", n);
      cpsi = add_column(ts, "yaw_deg", "deg", n);
    }
    Real max_dtheta = 0, max_dq = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const FlightState &x = tr.states[k];
      const Mat3 Rk = x.R_GB();
      const Vec3 vb = kFlip * (Rk.transpose() * (x.velocity_m_s - setup.body.wind_m_s));
      const Vec3 wb = kFlip * x.omega_body_rad_s;
      ts.columns[ct][k] = tr.t_s[k];
      ts.columns[cc][k] = tr.t_s[k] * cfg.frequency_hz;
      ts.columns[cx][k] = x.position_m.x();
      ts.columns[cz][k] = x.position_m.z();
      ts.columns[cu][k] = vb.x();
      ts.columns[cw][k] = vb.z();
      ts.columns[cq][k] = wb.y() * kRadToDeg;
      // Z-Y-X (yaw, pitch, roll) Euler angles of the flight-dynamics axes (earth: x forward,
      // y right, z down)
      const Mat3 Rfd = Mat3(kFlip) * Rk * Mat3(kFlip);
      // longitudinal: atan2 of the body axis, unwrapped row to row (no fold at 90 deg);
      // six degrees of freedom: the Z-Y-X pitch, in [-90, 90] deg
      Real theta = fc.six_dof ? -std::asin(std::clamp(Rfd(2, 0), -1.0, 1.0))
                              : std::atan2(-Rfd(2, 0), Rfd(0, 0));
      if (!fc.six_dof && k > 0) {
        const Real prev = ts.columns[cth][k - 1] * kDegToRad;
        theta += 2 * kPi * std::round((prev - theta) / (2 * kPi));
      }
      ts.columns[cth][k] = theta * kRadToDeg;
      ts.columns[cfx][k] = tr.rates[k].aero_force_N.x();
      ts.columns[cfz][k] = tr.rates[k].aero_force_N.z();
      ts.columns[cm][k] = -tr.rates[k].aero_moment_cg_Nm.y();
      if (fc.six_dof) {
        ts.columns[cy][k] = x.position_m.y();
        ts.columns[cv][k] = vb.y();
        ts.columns[cp][k] = wb.x() * kRadToDeg;
        ts.columns[cr][k] = wb.z() * kRadToDeg;
        ts.columns[cphi][k] = std::atan2(Rfd(2, 1), Rfd(2, 2)) * kRadToDeg;
        ts.columns[cpsi][k] = std::atan2(Rfd(1, 0), Rfd(0, 0)) * kRadToDeg;
      }
      const Real theta_trim_deg = (chi - fc.pitch_perturbation_rad) * kRadToDeg;
      max_dtheta = std::max(max_dtheta, std::abs(ts.columns[cth][k] - theta_trim_deg));
      max_dq = std::max(max_dq, std::abs(ts.columns[cq][k]));
    }
    res.series_note = "free flight released from the " +
                      std::string(fc.trim_first ? "trimmed" : "given") +
                      " state plus the perturbation, every RK4 step; u, w, q in flight-dynamics "
                      "body axes (x forward, z down, q nose up)";
    s["free_flight_cycles"] = tr.t_s.back() * cfg.frequency_hz;
    s["free_flight_turned_over"] = fr.turned_over ? 1 : 0;
    s["free_flight_final_u_m_s"] = ts.columns[cu].back();
    s["free_flight_final_w_m_s"] = ts.columns[cw].back();
    s["free_flight_final_q_deg_s"] = ts.columns[cq].back();
    s["free_flight_final_theta_deg"] = ts.columns[cth].back();
    s["free_flight_final_x_m"] = ts.columns[cx].back();
    s["free_flight_final_z_m"] = ts.columns[cz].back();
    s["free_flight_max_pitch_change_deg"] = max_dtheta;
    s["free_flight_max_pitch_rate_deg_s"] = max_dq;
    an["free_flight"] = {{"degrees_of_freedom", fc.six_dof ? "six" : "longitudinal"},
                         {"turned_over", fr.turned_over},
                         {"note", fr.reason},
                         {"steps_per_cycle", steps}};
  }
  s["samples_per_cycle"] = fc.samples_per_cycle;
  res.analysis = std::move(an);
  res.element_evaluations += avg.element_evaluations();
  return finish_run(res, std::move(s), t0, control);
}

} // namespace wb
