#include "study/flexible_wing_run.hpp"

#include "cfd/flow_run.hpp"
#include "core/text.hpp"
#include "study/analysis_json.hpp"
#include "study/cfd_run.hpp"
#include "study/cycle_series.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace wb {

namespace {

std::string fmt(double x) { return number_text(x); }

// FlexibleWingFlow's field names (its SimError pointers, "/flexible_wing/<field>") and where
// the spec has them; controls/... and pitch_schedule_deg/... are the spec's already
struct FieldPath {
  const char *field, *path;
};
constexpr FieldPath kFieldPaths[] = {
    {"frequency_hz", "morphology/frequency_hz"},
    {"chord_m", "morphology/chord_m"},
    {"wing_length_m", "morphology/wing_length_m"},
    {"r2_m", "morphology/r2_m"},
    {"wings", "morphology/wings"},
    {"K", "morphology/K"},
    {"hinge_forward_m", "morphology/hinge_forward_m"},
    {"hinge_above_m", "morphology/hinge_above_m"},
    {"air_density_kg_m3", "morphology/air_density_kg_m3"},
    {"air_viscosity_m2_s", "morphology/air_viscosity_m2_s"},
    {"mass_kg", "morphology/mass_kg"},
    {"Iyy_kg_m2", "morphology/pitch_inertia_kg_m2"},
    {"gravity_m_s2", "morphology/gravity_m_s2"},
    {"flexible", "structure/flexible"},
    {"frequency_ratio", "structure/frequency_ratio"},
    {"youngs_modulus_Pa", "structure/youngs_modulus_Pa"},
    {"thickness_over_chord", "structure/thickness_over_chord"},
    {"wing_density_kg_m3", "structure/wing_density_kg_m3"},
    {"elements", "structure/elements"},
    {"spectral_radius", "structure/spectral_radius"},
    {"cells_per_chord", "grid/cells_per_chord"},
    {"domain_width_chords", "grid/domain_width_chords"},
    {"domain_height_chords", "grid/domain_height_chords"},
    {"hinge_height_fraction", "grid/hinge_height_fraction"},
    {"sponge_chords", "grid/sponge_chords"},
    {"sponge_time_s", "grid/sponge_time_s"},
    {"mask_thickness_cells", "grid/mask_thickness_cells"},
    {"cfl", "grid/cfl"},
    {"threads", "grid/threads"},
    {"tolerance", "coupling/tolerance_chords"},
    {"max_subiterations", "coupling/max_subiterations"},
    {"initial_relaxation", "coupling/initial_relaxation"},
};

// the derivatives per unit mass (X and Z over m, M over I_yy): units and key suffixes, in the
// order of kLongitudinalDerivativeNames
constexpr const char *kPerMassUnits[9] = {"1/s",       "1/s",     "m/(s rad)", "1/s",      "1/s",
                                          "m/(s rad)", "1/(m s)", "1/(m s)",   "1/(s rad)"};
constexpr const char *kPerMassKeys[9] = {"per_s",   "per_s",   "m_per_s_rad",
                                         "per_s",   "per_s",   "m_per_s_rad",
                                         "per_m_s", "per_m_s", "per_s_rad"};

Real to_deg(Real rad) { return rad * kRadToDeg; }

Json controls_json(const FlapControls &c) {
  return {{"amplitude_deg", to_deg(c.amplitude_rad)},
          {"stroke_plane_deg", to_deg(c.stroke_plane_rad)},
          {"offset_deg", to_deg(c.offset_rad)}};
}

Json residuals_json(const Eigen::Vector3d &r) {
  return {{"horizontal_force_over_weight", r[0]},
          {"vertical_force_minus_weight_over_weight", r[1]},
          {"pitch_moment_over_weight_wing_length", r[2]}};
}

Json cycle_json(const FlexibleWingCycle &c) {
  return {{"cycle", c.cycle},
          {"mean_X_N", c.mean_X_N},
          {"mean_Z_N", c.mean_Z_N},
          {"mean_M_N_m", c.mean_M_N_m},
          {"mean_force_X_N", c.mean_force_X_N},
          {"mean_force_Y_N", c.mean_force_Y_N},
          {"mean_power_W", c.mean_power_W},
          {"pitch_min_deg", to_deg(c.pitch_min_rad)},
          {"pitch_max_deg", to_deg(c.pitch_max_rad)},
          {"max_te_deflection_over_chord", c.max_te_deflection_over_chord},
          {"mean_subiterations", c.mean_subiterations},
          {"max_subiterations", c.max_subiterations},
          {"max_residual_chords", c.max_residual},
          {"unconverged_steps", c.unconverged_steps},
          {"max_cfl", c.max_cfl},
          {"mean_du_m_s2", c.mean_du_m_s2},
          {"mean_dw_m_s2", c.mean_dw_m_s2},
          {"mean_dq_rad_s2", c.mean_dq_rad_s2}};
}

Json chords_json(const std::vector<std::vector<Eigen::Vector2d>> &chords) {
  Json out = Json::array();
  for (const auto &ch : chords) {
    std::vector<Real> x, y;
    for (const auto &p : ch) {
      x.push_back(p.x());
      y.push_back(p.y());
    }
    out.push_back({{"x_m", x}, {"y_m", y}});
  }
  return out;
}

bool has_derivatives(const CfdWingAnalysis &a) { return !a.modes.empty(); }

Json wing_json(const CfdWingAnalysis &a, Real frequency_hz) {
  Json history = Json::array();
  for (const CfdTrimStep &t : a.trim_history) {
    Json step = controls_json(t.controls);
    step["residuals"] = {t.residuals[0], t.residuals[1], t.residuals[2]};
    history.push_back(step);
  }
  Json w = {{"flexible", a.flexible},
            {"controls", controls_json(a.controls)},
            {"trimmed", a.trimmed},
            {"residuals", residuals_json(a.residuals)},
            {"trim_history", history},
            {"hover", cycle_json(a.hover)},
            {"mean_subiterations", a.mean_subiterations},
            {"max_interface_residual_chords", a.max_residual},
            {"steps", a.steps}};
  if (has_derivatives(a)) {
    Json d = Json::object();
    for (std::size_t i = 0; i < 9; ++i) {
      Json &e = d[kLongitudinalDerivativeNames[i]];
      e = {{"value", a.derivatives[i]},
           {"unit", kLongitudinalDerivativeUnits[i]},
           {"per_mass", a.derivatives_per_mass[i]},
           {"per_mass_unit", kPerMassUnits[i]}};
      if (!a.derivative_samples.empty()) { // several starts: their mean, spread and values
        e["standard_error"] = a.derivative_std_error[i];
        e["per_mass_standard_error"] = a.derivative_std_error_per_mass[i];
        Json samples = Json::array();
        for (const auto &sample : a.derivative_samples)
          samples.push_back(sample[i]);
        e["samples"] = samples;
      }
    }
    w["derivatives"] = d;
    w["state"] = {"u_m_s", "w_m_s", "q_rad_s", "theta_rad"};
    w["A"] = matrix_json(a.A);
    w["modes"] = modes_json(a.modes, {"u", "w", "q", "theta"});
    Json per_s = Json::array(), per_beat = Json::array();
    for (const auto &z : eigenvalues(a.A)) {
      per_s.push_back(complex_json(z));
      per_beat.push_back(complex_json(z / frequency_hz));
    }
    w["eigenvalues_per_s"] = per_s;
    w["eigenvalues_per_wingbeat"] = per_beat;
    w["stable"] = a.stable;
    w["unstable_oscillatory_pairs"] = a.unstable_oscillatory_pairs;
    w["max_real_part_per_s"] = a.max_real_part_per_s;
  }
  Json ff = Json::array();
  for (const FreeFlightCycle &c : a.free_flight)
    ff.push_back({{"cycle", c.cycle},
                  {"x_m", c.body.x_m},
                  {"y_m", c.body.y_m},
                  {"theta_deg", to_deg(c.body.theta_rad)},
                  {"u_m_s", c.body.u_m_s},
                  {"w_m_s", c.body.w_m_s},
                  {"q_rad_s", c.body.q_rad_s}});
  w["free_flight"] = ff;
  w["chords"] = {{"tau", a.snapshot_tau},
                 {"hover", chords_json(a.hover_chords)},
                 {"perturbed", chords_json(a.perturbed_chords)}};
  return w;
}

void wing_summary(Json &s, const std::string &w, const CfdWingAnalysis &a) {
  const std::string p = w + "_";
  s[p + "amplitude_deg"] = to_deg(a.controls.amplitude_rad);
  s[p + "stroke_plane_deg"] = to_deg(a.controls.stroke_plane_rad);
  s[p + "offset_deg"] = to_deg(a.controls.offset_rad);
  s[p + "trimmed"] = a.trimmed ? 1 : 0;
  s[p + "residual_horizontal"] = a.residuals[0];
  s[p + "residual_vertical"] = a.residuals[1];
  s[p + "residual_pitch"] = a.residuals[2];
  s[p + "trim_evaluations"] = a.trim_history.size();
  s[p + "mean_X_N"] = a.hover.mean_X_N;
  s[p + "mean_Z_N"] = a.hover.mean_Z_N;
  s[p + "mean_M_N_m"] = a.hover.mean_M_N_m;
  s[p + "mean_power_W"] = a.hover.mean_power_W;
  s[p + "pitch_min_deg"] = to_deg(a.hover.pitch_min_rad);
  s[p + "pitch_max_deg"] = to_deg(a.hover.pitch_max_rad);
  s[p + "max_te_deflection_over_chord"] = a.hover.max_te_deflection_over_chord;
  s[p + "unconverged_steps"] = a.hover.unconverged_steps;
  s[p + "max_cfl"] = a.hover.max_cfl;
  s[p + "mean_subiterations"] = a.mean_subiterations;
  s[p + "max_interface_residual_chords"] = a.max_residual;
  s[p + "steps"] = a.steps;
  if (has_derivatives(a)) {
    for (std::size_t i = 0; i < 9; ++i) {
      const std::string name = kLongitudinalDerivativeNames[i];
      s[p + name + "_" + unit_key(kLongitudinalDerivativeUnits[i])] = a.derivatives[i];
      s[p + name + (i < 6 ? "_over_m_" : "_over_Iyy_") + kPerMassKeys[i]] =
          a.derivatives_per_mass[i];
      if (!a.derivative_samples.empty())
        s[p + name + (i < 6 ? "_over_m_" : "_over_Iyy_") + kPerMassKeys[i] + "_std_error"] =
            a.derivative_std_error_per_mass[i];
    }
    for (std::size_t k = 0; k < a.modes.size(); ++k) {
      const std::string m = p + "mode" + std::to_string(k + 1) + "_";
      s[m + "real_per_s"] = a.modes[k].eigenvalue.real();
      s[m + "imag_per_s"] = a.modes[k].eigenvalue.imag();
    }
    s[p + "max_real_part_per_s"] = a.max_real_part_per_s;
    s[p + "stable"] = a.stable ? 1 : 0;
    s[p + "unstable_oscillatory_pairs"] = a.unstable_oscillatory_pairs;
  }
  if (!a.free_flight.empty()) {
    const BodyPlaneState &b = a.free_flight.back().body;
    s[p + "free_flight_cycles"] = a.free_flight.size();
    s[p + "free_flight_theta_deg"] = to_deg(b.theta_rad);
    s[p + "free_flight_u_m_s"] = b.u_m_s;
    s[p + "free_flight_w_m_s"] = b.w_m_s;
  }
}

// the hover cycle of one wing: one row per time step, from the cycle's start (the row at
// tau = 0 is the cycle's last step end, one period on: the cycle is periodic)
TimeSeries hover_series(const CfdWingAnalysis &a, Real frequency_hz) {
  TimeSeries ts;
  const std::size_t n = a.hover_samples.size();
  const std::size_t c_tau = add_column(ts, "tau", "-", n), c_t = add_column(ts, "t_s", "s", n),
                    c_st = add_column(ts, "stroke_deg", "deg", n),
                    c_x = add_column(ts, "X_N", "N", n), c_z = add_column(ts, "Z_N", "N", n),
                    c_m = add_column(ts, "M_N_m", "N m", n),
                    c_fx = add_column(ts, "force_X_N", "N", n),
                    c_fy = add_column(ts, "force_Y_N", "N", n),
                    c_p = add_column(ts, "power_W", "W", n),
                    c_pp = add_column(ts, "passive_pitch_deg", "deg", n),
                    c_te = add_column(ts, "te_deflection_over_chord", "-", n),
                    c_it = add_column(ts, "subiterations", "-", n),
                    c_r = add_column(ts, "residual_chords", "chords", n),
                    c_cfl = add_column(ts, "cfl", "-", n);
  for (std::size_t i = 0; i < n; ++i) {
    // sample j ends at tau = (j + 1) / n of the cycle
    const FlexibleWingSample &s = a.hover_samples[(i + n - 1) % n];
    const Real tau = static_cast<Real>(i) / static_cast<Real>(n);
    ts.columns[c_tau][i] = tau;
    ts.columns[c_t][i] = tau / frequency_hz;
    ts.columns[c_st][i] = to_deg(s.stroke_rad);
    ts.columns[c_x][i] = s.X_N;
    ts.columns[c_z][i] = s.Z_N;
    ts.columns[c_m][i] = s.M_N_m;
    ts.columns[c_fx][i] = s.force_X_N;
    ts.columns[c_fy][i] = s.force_Y_N;
    ts.columns[c_p][i] = s.power_W;
    ts.columns[c_pp][i] = to_deg(s.passive_pitch_rad);
    ts.columns[c_te][i] = s.te_deflection_over_chord;
    ts.columns[c_it][i] = s.subiterations;
    ts.columns[c_r][i] = s.residual;
    ts.columns[c_cfl][i] = s.cfl;
  }
  return ts;
}

} // namespace

std::string flexible_wing_spec_pointer(const std::string &setup_pointer) {
  const std::string prefix = "/flexible_wing/";
  if (setup_pointer.rfind(prefix, 0) != 0)
    return setup_pointer;
  const std::string rest = setup_pointer.substr(prefix.size());
  const std::size_t slash = rest.find('/');
  const std::string field = rest.substr(0, slash);
  const std::string tail = slash == std::string::npos ? "" : rest.substr(slash);
  for (const FieldPath &f : kFieldPaths)
    if (field == f.field)
      return prefix + f.path + tail;
  return setup_pointer;
}

FlexibleWingEstimate estimate_flexible_wing(const FlexibleWingConfig &c) {
  const FlexibleWingSetup &S = c.setup;
  FlexibleWingEstimate e;
  // the grid and the time step as FlexibleWingFlow's constructor makes them
  e.cells_x = static_cast<int>(std::lround(S.domain_width_chords * S.cells_per_chord / 2.0) * 2);
  e.cells_y = static_cast<int>(std::lround(S.domain_height_chords * S.cells_per_chord / 2.0) * 2);
  e.steps_per_cycle = static_cast<int>(std::min<Real>(FlexibleWingFlow::cycle_steps(S, c.controls),
                                                      FlexibleWingFlow::kMaxStepsPerCycle));
  e.solver_bytes = static_cast<double>(cfd::FlowSolver<2>::estimate_bytes({e.cells_x, e.cells_y}));
  e.bytes = 2 * e.solver_bytes; // the solver and the checkpoints of the coupling and analysis
  // analyse_cfd_hover re-trims the rigid wing only when it trims at all
  CfdHoverOptions both = c.options;
  both.trim_rigid = both.trim && both.trim_rigid;
  CfdHoverOptions alone = both;
  alone.rigid_comparison = false;
  e.flexible_cycles = static_cast<double>(cfd_hover_cycles(alone));
  e.rigid_cycles = static_cast<double>(cfd_hover_cycles(both)) - e.flexible_cycles;
  const double sub = S.flexible ? kFlexibleWingSubiterationsPerStep : 1.0;
  e.flow_steps = e.steps_per_cycle * (sub * e.flexible_cycles + e.rigid_cycles);
  e.cell_steps = e.flow_steps * static_cast<double>(e.cells_x) * static_cast<double>(e.cells_y);
  e.seconds = e.cell_steps * cfd::kNsPerCellStep * 1e-9 /
              (1 + cfd::kThreadGain * (std::max(1, S.threads) - 1));
  return e;
}

std::vector<Problem> flexible_wing_limit_problems(const FlexibleWingConfig &c,
                                                  double max_memory_bytes, double max_work) {
  std::vector<Problem> out;
  const FlexibleWingEstimate e = estimate_flexible_wing(c);
  const std::string grid = std::to_string(e.cells_x) + " x " + std::to_string(e.cells_y) + " cells";
  if (max_memory_bytes > 0 && e.bytes > max_memory_bytes)
    out.push_back({"/flexible_wing/grid/cells_per_chord",
                   "the /flexible_wing run needs about " + fmt(e.bytes / 1048576.0) + " MiB (" +
                       grid + ": solver " + fmt(e.solver_bytes / 1048576.0) +
                       " MiB, twice for the checkpoints); the limit is " +
                       fmt(max_memory_bytes / 1048576.0) +
                       " MiB: coarsen the grid (cells_per_chord) or shrink the domain"});
  const double work = e.cell_steps / kCellStepsPerWork;
  if (max_work > 0 && work > max_work)
    out.push_back(
        {"/flexible_wing/analysis",
         "the /flexible_wing run takes " + std::string(c.options.trim ? "up to " : "about ") +
             fmt(e.flexible_cycles + e.rigid_cycles) + " wingbeats (" +
             (c.options.trim ? "every trim iteration counted; " : "") + fmt(e.flexible_cycles) +
             " of the flexible wing at " + fmt(kFlexibleWingSubiterationsPerStep) +
             " flow sub-iterations a step, " + fmt(e.rigid_cycles) + " of the rigid wing) x " +
             std::to_string(e.steps_per_cycle) + " steps on " + grid + " = " + fmt(e.cell_steps) +
             " cell steps (" + fmt(work) + " units of work, one per " + fmt(kCellStepsPerWork) +
             " cell steps; " + (c.options.trim ? "at most about " : "about ") + fmt(e.seconds) +
             " s on " + std::to_string(c.setup.threads) + " threads); the limit is " +
             fmt(max_work) +
             " units: fewer cycles (startup, settle, average, trim iterations, derivatives, the "
             "rigid comparison) or a coarser grid"});
  return out;
}

RunResult run_flexible_wing(const RunConfig &cfg, const RunControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  const FlexibleWingConfig &fc = cfg.flexible_wing;
  const FlexibleWingSetup &S = fc.setup;
  RunResult res;
  CfdHoverOptions o = fc.options;
  if (control.progress)
    o.progress = [&control](const std::string &stage, Real fraction) {
      control.progress(fraction, stage);
    };
  const std::atomic<bool> *stop = control.stop;
  if (stop)
    o.stop = [stop] { return stop->load(std::memory_order_relaxed); };
  CfdHoverResult r;
  try {
    r = analyse_cfd_hover(S, fc.controls, o);
  } catch (const SimError &e) { // the setup's pointers are the spec's
    std::vector<Problem> ps;
    for (const Problem &p : e.problems())
      ps.push_back({flexible_wing_spec_pointer(p.pointer), p.message});
    throw SimError(e.kind(), ps);
  }
  if (!r.ok) {
    const bool stopped = stop && stop->load();
    res.status = stopped ? RunStatus::kCancelled : RunStatus::kFailed;
    res.error = (stopped ? "cancelled: " : "the flexible-wing analysis failed: ") + r.failure;
    return res;
  }

  const FlexibleWingScales &sc = r.scales;
  const Real f = S.frequency_hz;
  Json s = Json::object();
  s["reference_velocity_m_s"] = sc.reference_velocity_m_s;
  s["reynolds_number"] = sc.reynolds;
  s["reduced_frequency"] = sc.reduced_frequency;
  s["frequency_ratio"] = sc.frequency_ratio;
  s["youngs_modulus_Pa"] = sc.youngs_modulus_Pa;
  s["beam_pi0"] = sc.pi0;
  s["beam_pi1"] = sc.pi1;
  s["cells_x"] = sc.cells_x;
  s["cells_y"] = sc.cells_y;
  s["cells"] = static_cast<double>(sc.cells_x) * sc.cells_y;
  s["cell_size_m"] = sc.h_m;
  s["steps_per_cycle"] = sc.steps_per_cycle;
  s["dt_s"] = sc.dt_s;
  s["weight_N"] = sc.weight_N;
  s["velocity_perturbation_m_s"] = o.velocity_fraction * sc.reference_velocity_m_s;
  s["rate_perturbation_rad_s"] = o.rate_fraction * 2 * kPi * f;
  s["analysis_wall_time_s"] = r.wall_s;

  Json wings = Json::object();
  const CfdWingAnalysis *primary = nullptr;
  for (const CfdWingAnalysis *a : {&r.flexible, &r.rigid}) {
    if (!a->done)
      continue;
    const std::string name = a->flexible ? "flexible" : "rigid";
    if (wings.contains(name))
      continue;
    wing_summary(s, name, *a);
    wings[name] = wing_json(*a, f);
    if (!primary)
      primary = a;
    else
      res.tables["rigid_hover_cycle"] = hover_series(*a, f);
  }
  if (!primary) {
    res.status = RunStatus::kFailed;
    res.error = "the flexible-wing analysis ended without a wing";
    return res;
  }
  res.series = hover_series(*primary, f);
  res.series_note =
      std::string("the ") + (primary->flexible ? "flexible" : "rigid") +
      " wing's hover cycle at its trimmed controls, one row per time step; tau = f t from the "
      "cycle's start (the row at tau = 0 is the cycle's last step, one period on); loads of "
      "the insect (wings x span x the strip's), X forward and Z down in body axes, M nose up "
      "about the centre of mass, force_X/Y global (X forward, Y up); passive pitch from the "
      "chord normal to the stroke plane, trailing edge towards the forward stroke +; residual: "
      "RMS interface residual of the coupling. The rigid wing's hover cycle: "
      "tables.rigid_hover_cycle";

  res.analysis = {
      {"kind", "flexible_wing_cfd"},
      {"model", "2D incompressible Navier-Stokes strip at r2 (engine/cfd), chordwise "
                "Euler-Bernoulli beam strongly coupled (Dirichlet-Neumann, Aitken), seed 001"},
      {"axes", "body axes x forward, z down, q and M nose up; the grid's plane X forward, Y up; "
               "chord points relative to the centre of mass"},
      {"scales",
       {{"reference_velocity_m_s", sc.reference_velocity_m_s},
        {"reynolds_number", sc.reynolds},
        {"reduced_frequency", sc.reduced_frequency},
        {"beam_pi0", sc.pi0},
        {"beam_pi1", sc.pi1},
        {"youngs_modulus_Pa", sc.youngs_modulus_Pa},
        {"frequency_ratio", sc.frequency_ratio},
        {"cell_size_m", sc.h_m},
        {"cells", {sc.cells_x, sc.cells_y}},
        {"steps_per_cycle", sc.steps_per_cycle},
        {"dt_s", sc.dt_s},
        {"mask_thickness_m", sc.mask_thickness_m},
        {"weight_N", sc.weight_N}}},
      {"reference",
       {{"frequency_hz", f},
        {"chord_m", S.chord_m},
        {"wing_length_m", S.wing_length_m},
        {"r2_m", S.r2_m},
        {"wings", S.wings},
        {"mass_kg", S.mass_kg},
        {"pitch_inertia_kg_m2", S.Iyy_kg_m2},
        {"gravity_m_s2", S.gravity_m_s2},
        {"initial_controls", controls_json(fc.controls)}}},
      {"perturbations",
       {{"velocity_m_s", o.velocity_fraction * sc.reference_velocity_m_s},
        {"rate_rad_s", o.rate_fraction * 2 * kPi * f},
        {"derivative_settle_cycles", o.derivative_settle_cycles},
        {"derivative_average_cycles", o.derivative_average_cycles},
        {"derivative_starts", o.derivative_starts}}},
      {"wings", wings}};
  return finish_run(res, std::move(s), t0, control);
}

} // namespace wb
