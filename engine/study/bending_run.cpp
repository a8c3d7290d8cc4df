#include "study/bending_run.hpp"

#include "study/cycle_series.hpp"

#include <chrono>

namespace wb {

RunResult run_spanwise_bending(const RunConfig &cfg, const RunControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  RunControl first = control;
  if (control.progress)
    first.progress = [&](double f, const std::string &m) { control.progress(0.5 * f, m); };
  RunResult res = run_quasi_steady(cfg, first);
  if (res.status != RunStatus::kSucceeded)
    return res;

  // the same air as the rigid run: the free stream plus its converged downwash
  BodyMotion body = cfg.body;
  const Json &s = res.summary;
  body.wind_m_s +=
      Vec3(s.value("induced_velocity_x_m_s", 0.0), s.value("induced_velocity_y_m_s", 0.0),
           s.value("induced_velocity_z_m_s", 0.0));
  const WingMotion motion(cfg.angles, body, cfg.insect.body.hinge_right_m);
  BendingControl bc;
  bc.stop = control.stop;
  if (control.progress)
    bc.progress = [&](double f, const std::string &m) { control.progress(0.5 + 0.5 * f, m); };
  BendingOptions opt = cfg.bending.options;
  opt.steps_per_cycle = cfg.sim.steps_per_cycle;
  const BendingResult br =
      analyze_spanwise_bending(cfg.insect.wing, motion, cfg.aero, cfg.frequency_hz, opt, bc);
  if (br.status != BendingStatus::kSucceeded) {
    res.status =
        br.status == BendingStatus::kCancelled ? RunStatus::kCancelled : RunStatus::kFailed;
    res.error = "bending analysis: " + br.error;
    return res;
  }

  for (const auto &[key, value] : br.summary.entries())
    res.summary["bending_" + key] = value;
  // the bending rows are the rigid run's rows (same steps, same cycle): columns side by side
  TimeSeries &ts = res.series;
  for (const BendingColumn &c : br.series.columns()) {
    const std::string name = c.name;
    if (name == "t_s" || name == "phi_deg" || name == "eta_deg")
      continue;
    if (c.values->size() != ts.rows()) {
      res.status = RunStatus::kFailed;
      res.error = "bending analysis: " + std::to_string(c.values->size()) + " rows for " +
                  std::to_string(ts.rows()) + " time-series rows";
      return res;
    }
    ts.names.push_back("bending_" + name);
    ts.units.push_back(c.unit);
    ts.columns.push_back(*c.values);
  }
  // spanwise profiles in long form: one row per (bin, blade)
  const SpanwiseProfiles &p = br.profiles;
  const std::size_t nb = p.blades(), bins = static_cast<std::size_t>(p.bins);
  TimeSeries prof;
  auto add = [&](const std::string &name, const std::string &unit) {
    prof.names.push_back(name);
    prof.units.push_back(unit);
    prof.columns.emplace_back();
    prof.columns.back().reserve(nb * bins);
    return prof.columns.size() - 1;
  };
  const std::size_t c_bin = add("bin", "-"), c_start = add("bin_start_cycle", "cycle"),
                    c_r = add("r_m", "m"), c_st = add("station_m", "m"),
                    c_ei = add("EI_N_m2", "N m^2"), c_h = add("thickness_m", "m");
  for (std::size_t b = 0; b < bins; ++b)
    for (std::size_t j = 0; j < nb; ++j) {
      prof.columns[c_bin].push_back(static_cast<Real>(b));
      prof.columns[c_start].push_back(p.bin_start_cycle[b]);
      prof.columns[c_r].push_back(p.r_m[j]);
      prof.columns[c_st].push_back(p.station_m[j]);
      prof.columns[c_ei].push_back(p.ei_Nm2[j]);
      prof.columns[c_h].push_back(p.thickness_m[j]);
    }
  for (const BendingColumn &c : p.columns()) {
    const std::size_t k = add(c.name, c.unit);
    prof.columns[k] = *c.values; // already [bin * blades + blade]
  }
  res.tables["spanwise_profiles"] = std::move(prof);
  Json summary = std::move(res.summary);
  return finish_run(res, std::move(summary), t0, control);
}

} // namespace wb
