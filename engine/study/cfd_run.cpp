#include "study/cfd_run.hpp"

#include "cfd/field_io.hpp"
#include "core/text.hpp"
#include "study/cycle_series.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace wb {

namespace {

std::string fmt(double x) { return number_text(x); }

// bytes of one field file with `fields` blocks of n cells (cfd/field_io.hpp)
double field_file_size(double cells, int fields) { return 96 + fields * (16 + 4 * cells); }
constexpr int kFieldsPerOutput = 4; // vorticity, u, v, mask

// ---- statistics over a window of samples (trapezoidal weights in time) ----

struct Stats {
  Real mean = 0, rms = 0, amplitude = 0; // rms of the fluctuation; half peak to peak
};

Stats stats_of(const std::vector<Real> &t, const std::vector<Real> &x, std::size_t i0,
               std::size_t i1) {
  Stats s;
  if (i1 <= i0)
    return s;
  if (i1 - i0 == 1) {
    s.mean = x[i0];
    return s;
  }
  Real w_sum = 0, sum = 0;
  auto weight = [&](std::size_t i) {
    const Real left = i > i0 ? t[i] - t[i - 1] : 0, right = i + 1 < i1 ? t[i + 1] - t[i] : 0;
    return 0.5 * (left + right);
  };
  Real lo = x[i0], hi = x[i0];
  for (std::size_t i = i0; i < i1; ++i) {
    const Real w = weight(i);
    w_sum += w;
    sum += w * x[i];
    lo = std::min(lo, x[i]);
    hi = std::max(hi, x[i]);
  }
  s.mean = w_sum > 0 ? sum / w_sum : x[i0];
  Real var = 0;
  for (std::size_t i = i0; i < i1; ++i)
    var += weight(i) * (x[i] - s.mean) * (x[i] - s.mean);
  s.rms = w_sum > 0 ? std::sqrt(var / w_sum) : 0;
  s.amplitude = 0.5 * (hi - lo);
  return s;
}

// The averaging window of one body: the second half of the run, shortened to whole shedding
// periods between the first and the last zero up-crossing of the lift fluctuation there when
// the lift oscillates (three crossings or more, amplitude above 1e-3).
struct Window {
  std::size_t i0 = 0, i1 = 0;    // samples [i0, i1)
  std::vector<Real> crossings_s; // up-crossing times in the second half [s]
  Real period_s = 0;             // 0: no shedding found
};

Window averaging_window(const std::vector<Real> &t, const std::vector<Real> &cl) {
  Window w;
  const std::size_t n = t.size();
  w.i1 = n;
  if (n == 0)
    return w;
  const Real half = 0.5 * t.back();
  while (w.i0 + 1 < n && t[w.i0] < half)
    ++w.i0;
  const Stats s = stats_of(t, cl, w.i0, n);
  if (!(s.amplitude > 1e-3))
    return w;
  for (std::size_t i = w.i0 + 1; i < n; ++i) {
    const Real a = cl[i - 1] - s.mean, b = cl[i] - s.mean;
    if (a < 0 && b >= 0)
      w.crossings_s.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-a / (b - a)));
  }
  if (w.crossings_s.size() < 3)
    return w;
  const Real first = w.crossings_s.front(), last = w.crossings_s.back();
  w.period_s = (last - first) / static_cast<Real>(w.crossings_s.size() - 1);
  std::size_t j0 = w.i0, j1 = n;
  while (j0 < n && t[j0] < first)
    ++j0;
  while (j1 > j0 && t[j1 - 1] > last)
    --j1;
  if (j1 - j0 >= 4) {
    w.i0 = j0;
    w.i1 = j1;
  }
  return w;
}

Real round_to(Real v, int digits) {
  if (v == 0 || !std::isfinite(v))
    return v;
  const Real e = std::pow(10.0, digits - 1 - std::floor(std::log10(std::abs(v))));
  return std::round(v * e) / e;
}

// the vorticity of the solver decimated to at most kSnapshotMaxX x kSnapshotMaxY nodes by
// block means, with the bodies' mask (block mean of the cell-centred mask >= 1/2)
Json vorticity_snapshot(const cfd::FlowSolver<2> &s) {
  const auto &g = s.grid();
  const int nx = g.n(0), ny = g.n(1);
  std::vector<Real> w, chi;
  s.vorticity(w);
  s.centred_mask(chi);
  const int k = std::max(
      {1, (nx + kSnapshotMaxX - 1) / kSnapshotMaxX, (ny + kSnapshotMaxY - 1) / kSnapshotMaxY});
  const int mx = nx / k, my = ny / k;
  std::vector<Real> values(static_cast<std::size_t>(mx) * static_cast<std::size_t>(my));
  std::vector<int> mask(values.size());
  for (int bj = 0; bj < my; ++bj)
    for (int bi = 0; bi < mx; ++bi) {
      Real sw = 0, sc = 0;
      for (int j = bj * k; j < (bj + 1) * k; ++j)
        for (int i = bi * k; i < (bi + 1) * k; ++i) {
          const auto at = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                          static_cast<std::size_t>(i);
          sw += w[at];
          sc += chi[at];
        }
      const auto at = static_cast<std::size_t>(bj) * static_cast<std::size_t>(mx) +
                      static_cast<std::size_t>(bi);
      values[at] = round_to(sw / (k * k), 4);
      mask[at] = sc / (k * k) >= 0.5 ? 1 : 0;
    }
  const Real h = g.h();
  // vorticity sits at the cells' upper-right corners: block centre (k - 1) / 2 + 1 cells in
  const Real x0 = g.origin()[0] + (0.5 * (k - 1) + 1) * h,
             y0 = g.origin()[1] + (0.5 * (k - 1) + 1) * h;
  return {{"time_s", s.time()},
          {"nx", mx},
          {"ny", my},
          {"decimation", k},
          {"x_m", {x0, x0 + (mx - 1) * k * h}},
          {"y_m", {y0, y0 + (my - 1) * k * h}},
          {"values_1_s", values},
          {"mask", mask}};
}

std::vector<float> to_float(const std::vector<Real> &v) { return {v.begin(), v.end()}; }

cfd::FieldFile field_file(const cfd::FlowSolver<2> &s) {
  cfd::FieldFile f;
  f.dim = 2;
  f.n = {s.grid().n(0), s.grid().n(1), 1};
  f.h_m = s.grid().h();
  f.origin_m = {s.grid().origin()[0], s.grid().origin()[1], 0};
  f.time_s = s.time();
  std::vector<Real> buf;
  s.vorticity(buf);
  f.names.push_back("vorticity 1/s");
  f.values.push_back(to_float(buf));
  s.centred_velocity(0, buf);
  f.names.push_back("u m/s");
  f.values.push_back(to_float(buf));
  s.centred_velocity(1, buf);
  f.names.push_back("v m/s");
  f.values.push_back(to_float(buf));
  s.centred_mask(buf);
  f.names.push_back("mask -");
  f.values.push_back(to_float(buf));
  return f;
}

// "field_t0012.345.wbf"
std::string field_name(Real t) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "field_t%08.3f.wbf", t);
  return buf;
}

} // namespace

CfdEstimate estimate_cfd(const CfdConfig &c) {
  CfdEstimate e;
  const cfd::FlowEstimate f =
      cfd::estimate_flow(c.flow, c.duration_s, 1.5 * c.flow.reference_speed_m_s);
  const double cells = static_cast<double>(c.flow.cells[0]) * static_cast<double>(c.flow.cells[1]);
  e.solver_bytes = static_cast<double>(f.bytes);
  e.field_bytes =
      static_cast<double>(c.output_times_s.size()) * field_file_size(cells, kFieldsPerOutput);
  e.steps = f.steps;
  e.cell_steps = f.cell_steps;
  e.seconds = f.seconds;
  return e;
}

std::vector<Problem> cfd_limit_problems(const CfdConfig &c, double max_memory_bytes,
                                        double max_work) {
  std::vector<Problem> out;
  const CfdEstimate e = estimate_cfd(c);
  const std::string grid =
      std::to_string(c.flow.cells[0]) + " x " + std::to_string(c.flow.cells[1]) + " cells";
  if (max_memory_bytes > 0 && e.bytes() > max_memory_bytes)
    out.push_back({"/cfd/cells_per_length",
                   "the /cfd run needs about " + fmt(e.bytes() / 1048576.0) + " MiB (" + grid +
                       ": solver " + fmt(e.solver_bytes / 1048576.0) + " MiB, " +
                       std::to_string(c.output_times_s.size()) + " field snapshots " +
                       fmt(e.field_bytes / 1048576.0) + " MiB); the limit is " +
                       fmt(max_memory_bytes / 1048576.0) +
                       " MiB: coarsen the grid, shrink the domain or save fewer fields"});
  const double work = e.cell_steps / kCellStepsPerWork;
  if (max_work > 0 && work > max_work)
    out.push_back(
        {"/cfd/duration_s", "the /cfd run takes about " + fmt(e.steps) + " time steps on " + grid +
                                " = " + fmt(e.cell_steps) + " cell steps (" + fmt(work) +
                                " units of work, one per " + fmt(kCellStepsPerWork) +
                                " cell steps; about " + fmt(e.seconds) + " s on " +
                                std::to_string(c.flow.threads) + " threads); the limit is " +
                                fmt(max_work) + " units: shorten the run or coarsen the grid"});
  return out;
}

cfd::Motion2 cfd_motion(const CfdBodyConfig &b) {
  const Eigen::Vector2d x0 = b.position_m;
  const Real a0 = b.angle_rad;
  const CfdMotion m = b.motion;
  switch (m.type) {
  case CfdMotion::Type::kOscillation:
    return [x0, a0, m](Real t) {
      const Real w = 2 * kPi * m.frequency_hz, ph = w * t + m.phase_rad,
                 pp = ph + m.pitch_phase_rad;
      cfd::Pose2 p;
      p.centre = x0 + m.heave_amplitude_m * std::sin(ph) * m.heave_direction;
      p.velocity = m.heave_amplitude_m * w * std::cos(ph) * m.heave_direction;
      p.angle_rad = a0 + m.pitch_amplitude_rad * std::sin(pp);
      p.rate_rad_s = m.pitch_amplitude_rad * w * std::cos(pp);
      return p;
    };
  case CfdMotion::Type::kRotationPulse:
    return [x0, a0, m](Real t) {
      cfd::Pose2 p;
      p.centre = x0;
      p.angle_rad = a0 + m.rate_rad_s * std::clamp(t - m.start_s, 0.0, m.end_s - m.start_s);
      p.rate_rad_s = t > m.start_s && t < m.end_s ? m.rate_rad_s : 0;
      return p;
    };
  case CfdMotion::Type::kFixed:
    break;
  }
  return cfd::fixed_motion(x0, a0);
}

RunResult run_cfd(const RunConfig &cfg, const RunControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  const CfdConfig &cc = cfg.cfd;
  RunResult res;
  cfd::FlowSolver<2> solver(cc.flow);
  std::vector<std::unique_ptr<cfd::RigidBody2>> bodies;
  for (const CfdBodyConfig &b : cc.bodies) {
    bodies.push_back(std::make_unique<cfd::RigidBody2>(b.shape, cfd_motion(b), b.name));
    solver.add_body(bodies.back().get(), b.motion.type != CfdMotion::Type::kFixed);
  }

  cfd::FlowRunOptions<2> o;
  o.duration_s = cc.duration_s;
  o.output_times_s = cc.output_times_s;
  o.sample_interval_s = cc.sample_interval_s;
  o.progress = control.progress;
  o.stop = control.stop;
  if (cc.control_volume)
    o.control_volume = cc.control_volume_box;
  Json snapshot, fields = Json::array();
  // named by the requested time; the file's header and time_s carry the actual one (the first
  // step end at or after it: run_flow never shortens a step)
  o.on_output = [&](const cfd::FlowSolver<2> &s, Real requested_s) {
    const std::string name = field_name(requested_s);
    std::string bytes = cfd::encode_fields(field_file(s));
    fields.push_back({{"name", name},
                      {"requested_time_s", requested_s},
                      {"time_s", s.time()},
                      {"media_type", "application/octet-stream"},
                      {"size_bytes", bytes.size()},
                      {"fields", {"vorticity 1/s", "u m/s", "v m/s", "mask -"}}});
    res.artifacts.push_back({name, "application/octet-stream", std::move(bytes)});
    snapshot = vorticity_snapshot(s); // the last output's is kept
  };
  const cfd::FlowRunResult<2> fr = cfd::run_flow(solver, o);
  using Status = cfd::FlowRunResult<2>::Status;
  if (fr.status == Status::kCancelled) {
    res.status = RunStatus::kCancelled;
    res.error = fr.reason;
    return res;
  }
  if (fr.status == Status::kFailed) {
    res.status = RunStatus::kFailed;
    res.error = fr.reason;
    res.summary = {{"last_good_time_s", fr.last_good_time_s}, {"steps", fr.steps}};
    return res;
  }
  if (snapshot.is_null())
    snapshot = vorticity_snapshot(solver);

  // ---- time series ----
  const Real rho = cc.flow.density_kg_m3, U = cc.reference_speed_m_s, L = cc.reference_length_m;
  const Real q = 0.5 * rho * U * U * L; // [N/m]
  const Eigen::Vector2d e_d = cc.far_field_m_s.norm() > 0
                                  ? Eigen::Vector2d(cc.far_field_m_s.normalized())
                                  : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d e_l(-e_d.y(), e_d.x());
  const std::size_t n = fr.history.size();
  TimeSeries &ts = res.series;
  const std::size_t c_t = add_column(ts, "t_s", "s", n);
  struct BodyColumns {
    std::size_t cd, cl, cdp, clp, cm, fx, fy, p;
  };
  std::vector<BodyColumns> bc;
  for (std::size_t b = 0; b < cc.bodies.size(); ++b) {
    const std::string p = b == 0 ? "" : cc.bodies[b].name + "_";
    BodyColumns c{};
    c.cd = add_column(ts, p + "drag_coefficient", "-", n);
    c.cl = add_column(ts, p + "lift_coefficient", "-", n);
    c.cdp = add_column(ts, p + "pressure_drag_coefficient", "-", n);
    c.clp = add_column(ts, p + "pressure_lift_coefficient", "-", n);
    c.cm = add_column(ts, p + "moment_coefficient", "-", n);
    c.fx = add_column(ts, p + "force_x_N_per_m", "N/m", n);
    c.fy = add_column(ts, p + "force_y_N_per_m", "N/m", n);
    c.p = add_column(ts, p + "power_W_per_m", "W/m", n);
    bc.push_back(c);
  }
  const std::size_t c_cfl = add_column(ts, "cfl", "-", n),
                    c_div = add_column(ts, "max_divergence_1_s", "1/s", n),
                    c_ke = add_column(ts, "kinetic_energy_J_per_m", "J/m", n),
                    c_dt = add_column(ts, "dt_s", "s", n);
  std::size_t c_cvd = 0, c_cvl = 0;
  if (cc.control_volume) {
    c_cvd = add_column(ts, "control_volume_drag_coefficient", "-", n);
    c_cvl = add_column(ts, "control_volume_lift_coefficient", "-", n);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const cfd::FlowSample<2> &s = fr.history[i];
    ts.columns[c_t][i] = s.t_s;
    for (std::size_t b = 0; b < bc.size() && b < s.loads.size(); ++b) {
      const cfd::BodyLoads<2> &ld = s.loads[b];
      const Eigen::Vector2d f = ld.force, fp = ld.pressure_force;
      ts.columns[bc[b].cd][i] = f.dot(e_d) / q;
      ts.columns[bc[b].cl][i] = f.dot(e_l) / q;
      ts.columns[bc[b].cdp][i] = fp.dot(e_d) / q;
      ts.columns[bc[b].clp][i] = fp.dot(e_l) / q;
      ts.columns[bc[b].cm][i] = ld.moment.z() / (q * L);
      ts.columns[bc[b].fx][i] = f.x();
      ts.columns[bc[b].fy][i] = f.y();
      ts.columns[bc[b].p][i] = ld.power_W;
    }
    ts.columns[c_cfl][i] = s.cfl;
    ts.columns[c_div][i] = s.max_divergence_1_s;
    ts.columns[c_ke][i] = s.kinetic_energy_J;
    ts.columns[c_dt][i] = s.dt_s;
    if (cc.control_volume) {
      const Eigen::Vector2d f = s.control_volume_force.value_or(cfd::VecD<2>::Zero());
      ts.columns[c_cvd][i] = f.dot(e_d) / q;
      ts.columns[c_cvl][i] = f.dot(e_l) / q;
    }
  }
  res.series_note = "every sample of the run (sample_interval_s), t_s from the start; force "
                    "coefficients F / (1/2 rho U^2 L) with drag along the far field and lift "
                    "normal to it (anticlockwise), moments about each body's pose centre "
                    "(anticlockwise +) over 1/2 rho U^2 L^2, forces and powers per unit span";

  // ---- summary and analysis ----
  const auto &t = ts.columns[c_t];
  Json s = Json::object();
  Json bodies_out = Json::array();
  Window first_window;
  for (std::size_t b = 0; b < bc.size(); ++b) {
    const std::string p = b == 0 ? "" : cc.bodies[b].name + "_";
    const Window w = averaging_window(t, ts.columns[bc[b].cl]);
    if (b == 0)
      first_window = w;
    const Stats cd = stats_of(t, ts.columns[bc[b].cd], w.i0, w.i1),
                cl = stats_of(t, ts.columns[bc[b].cl], w.i0, w.i1),
                cdp = stats_of(t, ts.columns[bc[b].cdp], w.i0, w.i1),
                cm = stats_of(t, ts.columns[bc[b].cm], w.i0, w.i1),
                pw = stats_of(t, ts.columns[bc[b].p], w.i0, w.i1);
    Json v = {{"drag_coefficient_mean", cd.mean},
              {"drag_coefficient_rms", cd.rms},
              {"drag_coefficient_amplitude", cd.amplitude},
              {"lift_coefficient_mean", cl.mean},
              {"lift_coefficient_rms", cl.rms},
              {"lift_coefficient_amplitude", cl.amplitude},
              {"pressure_drag_coefficient_mean", cdp.mean},
              {"moment_coefficient_mean", cm.mean},
              {"power_mean_W_per_m", pw.mean},
              {"averaging_start_s", n ? t[w.i0] : 0.0},
              {"averaging_end_s", n ? t[w.i1 - 1] : 0.0}};
    if (w.period_s > 0) {
      v["strouhal_number"] = L / (w.period_s * U);
      v["shedding_period_s"] = w.period_s;
      v["shedding_periods"] = static_cast<Real>(w.crossings_s.size() - 1);
    }
    for (auto it = v.begin(); it != v.end(); ++it)
      s[p + it.key()] = *it;
    bodies_out.push_back({{"name", cc.bodies[b].name},
                          {"shape", cfd::shape_name(cc.bodies[b].shape.kind)},
                          {"summary", v},
                          {"lift_up_crossings_s", w.crossings_s}});
  }
  if (cc.control_volume) {
    const Stats cv = stats_of(t, ts.columns[c_cvd], first_window.i0, first_window.i1);
    s["control_volume_drag_coefficient_mean"] = cv.mean;
  }
  const int nx = cc.flow.cells[0], ny = cc.flow.cells[1];
  s["reynolds_number"] = cc.reynolds_number;
  s["cells"] = static_cast<double>(nx) * ny;
  s["cells_x"] = nx;
  s["cells_y"] = ny;
  s["cell_size_m"] = cc.flow.h_m;
  s["cells_per_length"] = cc.cells_per_length;
  s["steps"] = fr.steps;
  s["max_cfl"] = fr.max_cfl;
  s["max_divergence_1_s"] = fr.max_divergence_1_s;
  s["simulated_time_s"] = solver.time();
  s["field_outputs"] = res.artifacts.size();

  const Real h = cc.flow.h_m;
  const Eigen::Vector2d o0 = cc.flow.origin_m;
  res.analysis = {
      {"kind", "cfd"},
      {"model", "2D incompressible Navier-Stokes, volume penalization (engine/cfd, docs/CFD.md)"},
      {"reference",
       {{"length_m", L},
        {"speed_m_s", U},
        {"density_kg_m3", rho},
        {"viscosity_m2_s", cc.flow.viscosity_m2_s},
        {"reynolds_number", cc.reynolds_number},
        {"far_field_m_s", {cc.far_field_m_s.x(), cc.far_field_m_s.y()}},
        {"drag_direction", {e_d.x(), e_d.y()}},
        {"lift_direction", {e_l.x(), e_l.y()}}}},
      {"grid",
       {{"cells", {nx, ny}},
        {"cell_size_m", h},
        {"domain_x_m", {o0.x(), o0.x() + nx * h}},
        {"domain_y_m", {o0.y(), o0.y() + ny * h}},
        {"sponge_width_m", cc.flow.sponge_width_m},
        {"penalty_time_s", solver.penalty_time()},
        {"sponge_time_s", solver.sponge_time()},
        {"sponge_kind", cc.flow.vorticity_sponge ? "vorticity" : "velocity"}}},
      {"bodies", bodies_out},
      {"fields", fields},
      {"vorticity_snapshot", snapshot}};
  return finish_run(res, std::move(s), t0, control);
}

} // namespace wb
