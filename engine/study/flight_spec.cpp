// /flight and /control of a run spec (schemas/run_spec.schema.json; docs/FLIGHT.md and
// docs/CONTROL.md): what each member means is in the schema's descriptions.
#include "core/text.hpp"
#include "study/spec_reader.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace wb {

namespace {

int integer_in(Reader &rd, const std::string &ptr, int def, int lo, int hi) {
  if (!rd.has(ptr))
    return def;
  const Real v = rd.num(ptr);
  if (!(v >= lo && v <= hi) || v != std::floor(v)) {
    rd.fail(ptr, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return def;
  }
  return static_cast<int>(v);
}

Real number_in(Reader &rd, const std::string &ptr, Real def, Real lo, Real hi,
               const std::string &what = "") {
  const Real v = rd.num_or(ptr, def);
  if (!(v >= lo && v <= hi))
    rd.fail(ptr, "must be in [" + number_text(lo) + ", " + number_text(hi) + "]" +
                     (what.empty() ? "" : " " + what));
  return v;
}

// the stroke program's peak-to-peak amplitude [rad] over one cycle
Real stroke_peak_to_peak(const RunConfig &cfg) {
  Real lo = 1e300, hi = -1e300;
  for (int k = 0; k < 720; ++k) {
    const Real v = cfg.angles.phi->eval(k / (720 * cfg.frequency_hz)).v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return hi - lo;
}

// {"min", "max", "points"} -> evenly spaced values
std::vector<Real> axis(Reader &rd, const std::string &ptr, Real min, Real max, int points) {
  const Real lo = rd.num_or(ptr + "/min", min), hi = rd.num_or(ptr + "/max", max);
  const int n = integer_in(rd, ptr + "/points", points, 2, 401);
  if (!(hi > lo))
    rd.fail(ptr + "/max", "must be above min (" + number_text(lo) + ")");
  std::vector<Real> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    v[static_cast<std::size_t>(i)] = lo + (hi - lo) * i / (n - 1);
  return v;
}

std::vector<Control> control_names(Reader &rd, const std::string &ptr) {
  std::vector<Control> out;
  const Json *v = rd.get(ptr);
  if (!v || !v->is_array())
    return out;
  for (std::size_t i = 0; i < v->size(); ++i) {
    Control c;
    const std::string name =
        (*v)[i].is_string() ? (*v)[i].get<std::string>()
        : (*v)[i].is_object() && (*v)[i].contains("name") && (*v)[i]["name"].is_string()
            ? (*v)[i]["name"].get<std::string>()
            : "";
    if (!parse_control(name, c)) {
      rd.fail(ptr + "/" + std::to_string(i) + ((*v)[i].is_object() ? "/name" : ""),
              "must be one of stroke_amplitude, stroke_offset, stroke_plane, body_angle, "
              "rotation_offset");
      continue;
    }
    for (Control o : out)
      if (o == c)
        rd.fail(ptr + "/" + std::to_string(i), "names " + name + " twice");
    out.push_back(c);
  }
  return out;
}

} // namespace

void read_flight(Reader &rd, RunConfig &cfg) {
  const std::string f = "/flight";
  if (!rd.has(f))
    return;
  FlightConfig &fc = cfg.flight;
  fc.enabled = true;
  if (cfg.hinge.enabled || cfg.bending.enabled || cfg.chordwise.enabled)
    rd.fail(f, "flight dynamics take the rigid quasi-steady wing; they do not combine with "
               "/hinge, /bending or /chordwise");
  if (rd.has("/control"))
    rd.fail(f, "a spec has /flight or /control, not both");
  const std::string an = rd.str_or(f + "/analysis", "stability");
  fc.analysis = an == "trim"          ? FlightConfig::Analysis::kTrim
                : an == "free_flight" ? FlightConfig::Analysis::kFreeFlight
                                      : FlightConfig::Analysis::kStability;
  if (an != "trim" && an != "free_flight" && an != "stability")
    rd.fail(f + "/analysis", "must be one of trim, stability, free_flight");

  // trim
  const std::string t = f + "/trim";
  fc.trim_first = rd.bool_or(t + "/enabled", true);
  if (fc.analysis == FlightConfig::Analysis::kTrim && !fc.trim_first)
    rd.fail(t + "/enabled", "a trim analysis trims (set analysis to stability or free_flight to "
                            "use the kinematics as given)");
  fc.trim.tolerance = number_in(rd, t + "/tolerance", 1e-6, 1e-12, 0.1);
  fc.trim.max_iterations = integer_in(rd, t + "/max_iterations", 60, 1, 1000);
  const std::vector<Control> names = control_names(rd, t + "/controls");
  const Json *tv = rd.get(t + "/controls");
  for (std::size_t i = 0; i < names.size() && tv && tv->is_array(); ++i) {
    TrimVariable v;
    v.control = names[i];
    const std::string p = t + "/controls/" + std::to_string(i);
    const bool amp = names[i] == Control::kStrokeAmplitude;
    v.lower_rad = deg(rd.num_or(p + "/min_deg", amp ? 1 : -90));
    v.upper_rad = deg(rd.num_or(p + "/max_deg", amp ? 90 : 90));
    if (!(v.upper_rad > v.lower_rad))
      rd.fail(p + "/max_deg", "must be above min_deg");
    fc.trim.variables.push_back(v);
  }
  if (tv && tv->is_array() && tv->empty())
    rd.fail(t + "/controls", "names no control (leave it out for amplitude, stroke plane, offset)");

  fc.samples_per_cycle = integer_in(rd, f + "/samples_per_cycle", 1000, 16, 20000);
  StabilityOptions &so = fc.stability;
  so.step_fraction = number_in(rd, f + "/derivative_step", 0.02, 1e-5, 0.5,
                               "(a fraction of the reference velocity U and of 2 pi f)");
  if (rd.has(f + "/step_study")) {
    so.step_study = rd.nums(f + "/step_study");
    for (std::size_t i = 0; i < so.step_study.size(); ++i)
      if (!(so.step_study[i] >= 1e-5 && so.step_study[i] <= 0.5))
        rd.fail(f + "/step_study/" + std::to_string(i), "must be in [1e-05, 0.5]");
  }
  so.lateral = rd.bool_or(f + "/lateral", true);
  so.controls = rd.has(f + "/control_matrix") ? control_names(rd, f + "/control_matrix")
                                              : std::vector<Control>{};
  if (!rd.has(f + "/control_matrix")) {
    if (fc.trim.variables.empty())
      so.controls = {Control::kStrokeAmplitude, Control::kStrokePlane, Control::kStrokeOffset};
    else
      for (const auto &v : fc.trim.variables)
        if (v.control != Control::kBodyAngle)
          so.controls.push_back(v.control);
  }
  for (std::size_t i = 0; i < so.controls.size(); ++i)
    if (so.controls[i] == Control::kBodyAngle)
      rd.fail(f + "/control_matrix/" + std::to_string(i),
              "the body angle is a state (theta), not a control of B");

  if (cfg.body.pitch_rate_rad_s != 0)
    rd.fail("/kinematics/body_pitch_rate_rad_s",
            "flight dynamics start from a non-rotating body (q0 = 0); give a pitch rate as "
            "/flight/free_flight/perturbation/q_deg_s");
  if (cfg.angles.phi && cfg.frequency_hz > 0 && !(stroke_peak_to_peak(cfg) > 1e-6))
    rd.fail("/kinematics/phi", "flight dynamics need a flapping stroke (the stroke angle is "
                               "constant: no reference velocity, no lift)");

  // mass properties
  const Body &b = cfg.insect.body;
  const Real mw = cfg.insect.wing.blades.empty() ? 0 : cfg.insect.wing.mass_kg();
  if (!(b.mass_kg > 2 * mw))
    rd.fail("/insect/body/mass_kg",
            "flight dynamics need a body mass above both wings' (" + number_text(2 * mw) + " kg)");
  if (!(b.pitch_inertia_kg_m2 > 0))
    rd.fail("/insect/body/pitch_inertia_kg_m2", "flight dynamics need the body's pitch inertia");
  if (!(b.length_m > 0))
    rd.fail("/insect/body/length_m", "flight dynamics need the body length (lateral inertias)");
  if (rd.problems.empty()) {
    fc.body_inertia_kg_m2 =
        body_inertia_from_pitch(b.mass_kg - 2 * mw, b.length_m, b.pitch_inertia_kg_m2);
    const std::string in = f + "/body_inertia_kg_m2";
    if (rd.has(in + "/roll"))
      fc.body_inertia_kg_m2(0, 0) = number_in(rd, in + "/roll", 0, 1e-30, 1e3);
    if (rd.has(in + "/yaw"))
      fc.body_inertia_kg_m2(2, 2) = number_in(rd, in + "/yaw", 0, 1e-30, 1e3);
    if (rd.has(in + "/roll_yaw")) {
      // I_xz of flight-dynamics axes; the tensor element is -I_xz there, and +I_xz in the
      // engine's B (y and z flipped)
      const Real ixz = rd.num(in + "/roll_yaw");
      fc.body_inertia_kg_m2(0, 2) = fc.body_inertia_kg_m2(2, 0) = ixz;
    }
    const Mat3 &I = fc.body_inertia_kg_m2;
    if (!(I(0, 0) * I(2, 2) - I(0, 2) * I(0, 2) > 0))
      rd.fail(in + "/roll_yaw", "I_xx I_zz - I_xz^2 must be positive (" + number_text(I(0, 0)) +
                                    ", " + number_text(I(2, 2)) + ", " + number_text(I(0, 2)) +
                                    " kg m^2)");
  }

  // free flight
  const std::string ff = f + "/free_flight";
  fc.cycles = integer_in(rd, ff + "/cycles", 10, 1, kMaxCycles);
  const std::string dof = rd.str_or(ff + "/degrees_of_freedom", "longitudinal");
  fc.six_dof = dof == "six";
  const std::string pp = ff + "/perturbation";
  fc.perturbation.u = rd.num_or(pp + "/u_m_s", 0);
  fc.perturbation.v = rd.num_or(pp + "/v_m_s", 0);
  fc.perturbation.w = rd.num_or(pp + "/w_m_s", 0);
  fc.perturbation.p = deg(rd.num_or(pp + "/p_deg_s", 0));
  fc.perturbation.q = deg(rd.num_or(pp + "/q_deg_s", 0));
  fc.perturbation.r = deg(rd.num_or(pp + "/r_deg_s", 0));
  fc.pitch_perturbation_rad = deg(rd.num_or(pp + "/theta_deg", 0));
  if (!fc.six_dof && (fc.perturbation.v != 0 || fc.perturbation.p != 0 || fc.perturbation.r != 0))
    rd.fail(pp, "v, p and r perturb the lateral motion: set degrees_of_freedom to six");
  if (fc.analysis == FlightConfig::Analysis::kFreeFlight &&
      static_cast<double>(cfg.sim.blades) * cfg.sim.steps_per_cycle * fc.cycles * 4 > kMaxWork)
    rd.fail(ff + "/cycles", "blades x steps_per_cycle x cycles x 4 (RK4 stages) exceeds the "
                            "limit of 2e8 element evaluations per wing");
}

void read_control(Reader &rd, RunConfig &cfg, const std::filesystem::path &base_dir) {
  const std::string c = "/control";
  if (!rd.has(c))
    return;
  ControlConfig &cc = cfg.control;
  cc.enabled = true;
  if (cfg.hinge.enabled || cfg.bending.enabled || cfg.chordwise.enabled)
    rd.fail(c, "the pitch-control model does not combine with /hinge, /bending or /chordwise");
  const std::string an = rd.str_or(c + "/analysis", "linear");
  using A = ControlConfig::Analysis;
  cc.analysis = an == "delay_map"          ? A::kDelayMap
                : an == "delayed_response" ? A::kDelayedResponse
                : an == "fit"              ? A::kFit
                : an == "passive"          ? A::kPassive
                                           : A::kLinear;

  // body and scales from the insect and its kinematics (seed 003 p. 165)
  const Body &b = cfg.insect.body;
  PitchModel &m = cc.model;
  m.m_b_kg = b.mass_kg;
  m.Iyy_kg_m2 = b.pitch_inertia_kg_m2;
  m.theta_h_rad = cfg.body.body_angle_rad;
  m.n_hz = cfg.frequency_hz;
  if (!(b.pitch_inertia_kg_m2 > 0))
    rd.fail("/insect/body/pitch_inertia_kg_m2", "the pitch-control model needs I_yy");
  PitchScales &s = cc.scales;
  if (!cfg.insect.wing.blades.empty() && cfg.frequency_hz > 0 && cfg.angles.phi) {
    s.chord_m = cfg.insect.wing.mean_chord_m();
    s.wing_length_m = cfg.insect.wing.length_m;
    s.r2_hat = cfg.insect.wing.radius_of_moment(2);
    s.frequency_hz = cfg.frequency_hz;
    s.fluid_density_kg_m3 = cfg.aero.air_density_kg_m3;
    s.stroke_amplitude_rad = rd.has(c + "/stroke_amplitude_deg")
                                 ? deg(number_in(rd, c + "/stroke_amplitude_deg", 90, 1, 360))
                                 : stroke_peak_to_peak(cfg);
  }

  // passive coefficients
  const std::string p = c + "/passive";
  cc.passive_measured = rd.str_or(p + "/source", "given") == "measured";
  if (!cc.passive_measured) {
    m.X_xdot_N_s_m = rd.num(p + "/X_xdot_N_s_per_m");
    m.K_xdot_theta_N_s = rd.num(p + "/K_xdot_theta_N_s");
    m.M_thetadot_N_m_s = rd.num(p + "/M_thetadot_N_m_s_per_rad");
  }
  if (cc.analysis == A::kPassive && !cc.passive_measured)
    rd.fail(p + "/source", "the passive analysis measures the coefficients: set it to measured");

  // gains: totals K_xdot = X_xdot + K_xdot^a, K_thetadot = M_thetadot + K_thetadot^a (eqs. 15-16)
  const std::string g = c + "/gains";
  auto gain = [&](const std::string &si, const std::string &plus, GainKind kind) -> Real {
    if (rd.has(g + "/" + si) && rd.has(g + "/" + plus))
      rd.fail(g + "/" + plus, "give " + si + " or " + plus + ", not both");
    if (rd.has(g + "/" + plus))
      return s.frequency_hz > 0 ? gain_from_plus(rd.num(g + "/" + plus), kind, s) : 0;
    return rd.num_or(g + "/" + si, 0);
  };
  cc.total_K_xdot_N_s_m = gain("K_xdot_N_s_per_m", "K_xdot_plus", GainKind::kForcePerVelocity);
  cc.total_K_thetadot_N_m_s =
      gain("K_thetadot_N_m_s_per_rad", "K_thetadot_plus", GainKind::kTorquePerAngularVelocity);
  m.K_theta_N_m = gain("K_theta_N_m_per_rad", "K_theta_plus", GainKind::kTorquePerAngle);
  cc.gains_are_totals = rd.bool_or(g + "/totals", true);

  // stability map over (K_theta+, K_thetadot+), seed 003 Fig. 12
  cc.map_K_theta_plus = axis(rd, c + "/map/K_theta_plus", 0, 3, 31);
  cc.map_K_thetadot_plus = axis(rd, c + "/map/K_thetadot_plus", 0, 3, 31);

  // delays, simulation, disturbance
  cc.tau_theta_cycles = number_in(rd, c + "/delays/tau_theta_cycles", 0, 0, 100);
  cc.tau_thetadot_cycles = number_in(rd, c + "/delays/tau_thetadot_cycles", 0, 0, 100);
  cc.sim.duration_wingbeats = number_in(rd, c + "/simulation/cycles", 70, 1, 10000);
  cc.sim.steps_per_wingbeat = integer_in(rd, c + "/simulation/steps_per_cycle", 30, 4, 10000);
  cc.sim.unstable_pitch_rad = deg(number_in(rd, c + "/simulation/unstable_pitch_deg", 90, 1, 180));
  cc.disturbance.dtheta_rad = deg(rd.num_or(c + "/disturbance/pitch_deg", 20));
  cc.disturbance.thetadot_rad_s = deg(rd.num_or(c + "/disturbance/pitch_rate_deg_s", 0));
  cc.disturbance.xdot_m_s = rd.num_or(c + "/disturbance/velocity_m_s", 0);
  DelayMapOptions &dm = cc.delay_map;
  dm.tau_theta_max_wingbeats = number_in(rd, c + "/delay_map/tau_theta_max_cycles", 3, 0.01, 100);
  dm.tau_thetadot_max_wingbeats =
      number_in(rd, c + "/delay_map/tau_thetadot_max_cycles", 1, 0.01, 100);
  dm.n_tau_theta = integer_in(rd, c + "/delay_map/points_tau_theta", 31, 2, 201);
  dm.n_tau_thetadot = integer_in(rd, c + "/delay_map/points_tau_thetadot", 31, 2, 201);
  dm.disturbance = cc.disturbance;
  dm.sim = cc.sim;
  if (static_cast<double>(dm.n_tau_theta) * dm.n_tau_thetadot * cc.sim.duration_wingbeats *
          cc.sim.steps_per_wingbeat >
      kMaxWork)
    rd.fail(c + "/delay_map", "points x points x cycles x steps_per_cycle exceeds 2e8 steps");

  // passive sweeps (seed 003 Figs. 9-10)
  const std::string sw = c + "/passive_sweeps";
  if (rd.has(sw + "/advance_ratios"))
    cc.advance_ratios = rd.nums(sw + "/advance_ratios");
  if (rd.has(sw + "/pitch_rates_deg_per_stroke"))
    cc.pitch_rates_deg_per_stroke = rd.nums(sw + "/pitch_rates_deg_per_stroke");
  if (rd.has(sw + "/psi_add_deg"))
    cc.psi_add_deg = rd.nums(sw + "/psi_add_deg");
  cc.samples_per_cycle = integer_in(rd, sw + "/samples_per_cycle", 1000, 16, 20000);
  for (const auto &[name, v] :
       {std::pair<const char *, const std::vector<Real> *>{"advance_ratios", &cc.advance_ratios},
        {"pitch_rates_deg_per_stroke", &cc.pitch_rates_deg_per_stroke}})
    if (v->size() < 2 ||
        *std::min_element(v->begin(), v->end()) == *std::max_element(v->begin(), v->end()))
      rd.fail(sw + "/" + name, "needs at least two different values (the slope is a regression)");

  // trajectory to fit: inline arrays or a CSV file (t_s, x_m, theta_rad)
  if (cc.analysis == A::kFit) {
    const std::string tr = c + "/trajectory";
    if (rd.has(tr + "/csv")) {
      const Json *path = rd.get(tr + "/csv");
      const std::string name = path && path->is_string() ? path->get<std::string>() : "";
      if (base_dir.empty()) {
        rd.fail(tr + "/csv", "file references are not accepted here; give t_s, x_m and "
                             "theta_rad inline");
      } else {
        std::ifstream in(base_dir / name);
        std::stringstream ss;
        ss << in.rdbuf();
        if (!in) {
          rd.fail(tr + "/csv", "cannot read '" + name + "'");
        } else {
          const TrajectoryParse parsed = parse_trajectory_csv(ss.str());
          if (!parsed.ok)
            rd.fail(tr + "/csv", name + " line " + std::to_string(parsed.line) + ", column " +
                                     std::to_string(parsed.column) + ": " + parsed.error);
          cc.trajectory = parsed.data;
        }
      }
    } else {
      cc.trajectory.t_s = rd.nums(tr + "/t_s");
      cc.trajectory.x_m = rd.nums(tr + "/x_m");
      cc.trajectory.theta_rad = rd.nums(tr + "/theta_rad");
      if (cc.trajectory.x_m.size() != cc.trajectory.t_s.size())
        rd.fail(tr + "/x_m", "must have as many samples as t_s (" +
                                 std::to_string(cc.trajectory.t_s.size()) + ")");
      if (cc.trajectory.theta_rad.size() != cc.trajectory.t_s.size())
        rd.fail(tr + "/theta_rad", "must have as many samples as t_s (" +
                                       std::to_string(cc.trajectory.t_s.size()) + ")");
      for (std::size_t i = 1; i < cc.trajectory.t_s.size(); ++i)
        if (!(cc.trajectory.t_s[i] > cc.trajectory.t_s[i - 1])) {
          rd.fail(tr + "/t_s/" + std::to_string(i), "times must increase");
          break;
        }
    }
    if (rd.problems.empty() && cc.trajectory.size() < 8)
      rd.fail(tr, "needs at least 8 samples to fit three gains");
  }
}

} // namespace wb
