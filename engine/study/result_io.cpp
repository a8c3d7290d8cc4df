#include "study/result_io.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>

namespace wb {

std::string spec_hash(const Json &spec) {
  const std::string s = spec.dump();
  unsigned long long h = 1469598103934665603ULL;
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", h);
  return buf;
}

Json result_document(const RunConfig &cfg, const RunResult &res) {
  Json doc;
  doc["kind"] = "wingbeat.result";
  doc["metadata"] = {
      {"engine", "wingbeat"},
      {"engine_version", kEngineVersion},
      {"model", cfg.cfd.enabled ? "2D incompressible Navier-Stokes, immersed rigid bodies"
                : cfg.flexible_wing.enabled
                    ? "2D Navier-Stokes strip, chordwise flexible wing (seed 001)"
                : cfg.hinge.enabled   ? "quasi-steady blade element, passive feathering hinge"
                : cfg.flight.enabled  ? "quasi-steady blade element, rigid-body flight dynamics"
                : cfg.control.enabled ? "seed 003 linear pitch model (eqs. 13-23)"
                                      : "quasi-steady blade element"},
      {"spec_hash", spec_hash(cfg.spec)},
      {"spec_hash_algorithm", "fnv1a64"},
      {"wall_time_s", res.wall_time_s},
      {"element_evaluations", res.element_evaluations},
      {"convention", to_string(cfg.convention)}};
  doc["status"] = res.status == RunStatus::kSucceeded   ? "succeeded"
                  : res.status == RunStatus::kCancelled ? "cancelled"
                                                        : "failed";
  if (!res.error.empty())
    doc["error"] = res.error;
  doc["spec"] = cfg.spec;
  doc["summary"] = res.summary;
  if (!res.analysis.is_null())
    doc["analysis"] = res.analysis;
  if (cfg.sim.time_series && res.series.rows() > 0) {
    Json cols = Json::object();
    for (std::size_t i = 0; i < res.series.names.size(); ++i)
      cols[res.series.names[i]] = {{"unit", res.series.units[i]},
                                   {"values", res.series.columns[i]}};
    doc["time_series"] = {
        {"rows", res.series.rows()},
        {"columns", cols},
        {"note",
         cfg.cfd.enabled || cfg.flexible_wing.enabled
             ? res.series_note
             : (res.series_note.empty() ? std::string("last simulated cycle") : res.series_note) +
                   "; forces are the air's force on both wings, global frame (x "
                   "forward, y left, z up) unless the name says body or stroke; moments "
                   "about the body centre of mass, pitch nose up positive"}};
  }
  // binary outputs (CFD field files): files next to result.json, artifacts of the service
  for (const RunArtifact &a : res.artifacts)
    doc["artifacts"].push_back(
        {{"name", a.name}, {"media_type", a.media_type}, {"size_bytes", a.bytes.size()}});
  for (const auto &[name, table] : res.tables) {
    Json cols = Json::object();
    for (std::size_t i = 0; i < table.names.size(); ++i)
      cols[table.names[i]] = {{"unit", table.units[i]}, {"values", table.columns[i]}};
    doc["tables"][name] = {{"rows", table.rows()}, {"columns", cols}};
  }
  return doc;
}

void write_csv(const TimeSeries &ts, std::ostream &out) {
  for (std::size_t i = 0; i < ts.names.size(); ++i)
    out << (i ? "," : "") << ts.names[i];
  out << "\n" << std::setprecision(10);
  for (std::size_t r = 0; r < ts.rows(); ++r) {
    for (std::size_t i = 0; i < ts.columns.size(); ++i)
      out << (i ? "," : "") << ts.columns[i][r];
    out << "\n";
  }
}

void write_outputs(const RunConfig &cfg, const RunResult &res, const std::filesystem::path &dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw SimError(ErrorKind::kIo, "", "cannot create '" + dir.string() + "': " + ec.message());
  // write to temporary names and rename, so a reader never sees a partial result
  auto write_file = [&](const std::string &name, auto &&fill) {
    const auto tmp = dir / (name + ".tmp"), dst = dir / name;
    {
      std::ofstream f(tmp, std::ios::binary);
      if (!f)
        throw SimError(ErrorKind::kIo, "", "cannot write '" + tmp.string() + "'");
      fill(f);
      if (!f)
        throw SimError(ErrorKind::kIo, "", "error writing '" + tmp.string() + "'");
    }
    std::filesystem::rename(tmp, dst, ec);
    if (ec)
      throw SimError(ErrorKind::kIo, "", "cannot rename to '" + dst.string() + "'");
  };
  // the CSV and the artifacts first: result.json appears last, so its presence means the set
  // is complete
  for (const RunArtifact &a : res.artifacts) {
    if (a.name.empty() ||
        a.name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                 "0123456789_.-") != std::string::npos ||
        a.name[0] == '.')
      throw SimError(ErrorKind::kIo, "", "artifact name '" + a.name + "' is not a plain file name");
    write_file(a.name, [&](std::ostream &f) {
      f.write(a.bytes.data(), static_cast<std::streamsize>(a.bytes.size()));
    });
  }
  if (cfg.sim.csv)
    write_file("timeseries.csv", [&](std::ostream &f) { write_csv(res.series, f); });
  write_file("result.json",
             [&](std::ostream &f) { f << result_document(cfg, res).dump(1) << "\n"; });
}

void print_summary(const RunConfig &cfg, const RunResult &res, std::ostream &out) {
  const Json &s = res.summary;
  auto line = [&](const char *label, const char *key, double scale, const char *unit) {
    if (!s.contains(key))
      return;
    char buf[160];
    std::snprintf(buf, sizeof buf, "  %-38s %12.4g %s\n", label, s[key].get<double>() * scale,
                  unit);
    out << buf;
  };
  out << "wingbeat " << kEngineVersion << " - " << cfg.spec.value("name", cfg.insect.name) << "\n";
  if (!res.analysis.is_null()) {
    // flight and control runs: the analysis and its headline numbers (all in result.json)
    out << "  " << res.analysis.value("kind", std::string()) << " analysis, "
        << std::setprecision(3) << res.wall_time_s * 1e3 << " ms\n";
    line("trimmed stroke amplitude", "trim_stroke_amplitude_deg", 1, "deg");
    line("trimmed stroke-plane angle (to the body)", "trim_stroke_plane_deg", 1, "deg");
    line("trimmed stroke offset", "trim_stroke_offset_deg", 1, "deg");
    line("least stable longitudinal real part", "longitudinal_max_real_per_s", 1, "1/s");
    line("least stable lateral real part", "lateral_max_real_per_s", 1, "1/s");
    line("closed loop: largest real part", "closed_loop_max_real_per_s", 1, "1/s");
    line("open loop: largest real part", "open_loop_max_real_per_s", 1, "1/s");
    line("delay tolerance, pitch angle", "delay_tolerance_tau_theta_cycles", 1, "wingbeats");
    line("delay tolerance, pitch rate", "delay_tolerance_tau_thetadot_cycles", 1, "wingbeats");
    line("RMS pitch error (eq. 23)", "rms_pitch_error_deg", 1, "deg");
    line("passive X_xdot", "X_xdot_N_s_per_m", 1e3, "mN s/m");
    line("passive K_xdot_theta", "K_xdot_theta_N_s", 1e3, "mN s");
    line("passive M_thetadot", "M_thetadot_N_m_s_per_rad", 1e6, "uN m s/rad");
    line("fitted K_theta", "K_theta_fit", 1e6, "uN m/rad");
    line("free flight: largest pitch change", "free_flight_max_pitch_change_deg", 1, "deg");
    // CFD runs (the first body; analysis.bodies has every body)
    line("Reynolds number U L / nu", "reynolds_number", 1, "");
    line("grid cells", "cells", 1, "");
    line("time steps", "steps", 1, "");
    line("mean drag coefficient C_D", "drag_coefficient_mean", 1, "");
    line("lift coefficient amplitude", "lift_coefficient_amplitude", 1, "");
    line("lift coefficient rms", "lift_coefficient_rms", 1, "");
    line("Strouhal number f L / U", "strouhal_number", 1, "");
    line("largest CFL number", "max_cfl", 1, "");
    line("largest divergence", "max_divergence_1_s", 1, "1/s");
    // flexible-wing CFD runs (seed 001): the flexible wing, then the rigid comparison
    line("chord f / f1", "frequency_ratio", 1, "");
    line("flexible wing: stroke amplitude Z", "flexible_amplitude_deg", 1, "deg");
    line("flexible wing: stroke-plane angle beta", "flexible_stroke_plane_deg", 1, "deg");
    line("flexible wing: stroke offset zeta_phi", "flexible_offset_deg", 1, "deg");
    line("flexible wing: X_u / m", "flexible_X_u_over_m_per_s", 1, "1/s");
    line("flexible wing: M_q / I_yy", "flexible_M_q_over_Iyy_per_s_rad", 1, "1/(s rad)");
    line("flexible wing: largest real part", "flexible_max_real_part_per_s", 1, "1/s");
    line("rigid wing: X_u / m", "rigid_X_u_over_m_per_s", 1, "1/s");
    line("rigid wing: M_q / I_yy", "rigid_M_q_over_Iyy_per_s_rad", 1, "1/(s rad)");
    line("rigid wing: largest real part", "rigid_max_real_part_per_s", 1, "1/s");
    line("flexible wing: mean sub-iterations", "flexible_mean_subiterations", 1, "");
    return;
  }
  out << "  " << s.value("blades", 0) << " blades x " << s.value("steps_per_cycle", 0)
      << " steps x " << s.value("cycles", 0) << " cycles, " << std::setprecision(3)
      << res.wall_time_s * 1e3 << " ms\n";
  line("mean vertical force (two wings)", "vertical_force_mean_N", 1e6, "uN");
  line("  of which translational", "vertical_force_translational_mean_N", 1e6, "uN");
  line("  of which rotational", "vertical_force_rotational_mean_N", 1e6, "uN");
  line("  of which added mass", "vertical_force_added_mass_mean_N", 1e6, "uN");
  line("vertical force / body weight", "vertical_force_over_weight", 1, "");
  line("mean horizontal force (+ forward)", "horizontal_force_mean_N", 1e6, "uN");
  line("mean side force", "side_force_mean_N", 1e6, "uN");
  line("mean aerodynamic power", "aero_power_mean_W", 1e3, "mW");
  line("mean inertial power", "inertial_power_mean_W", 1e3, "mW");
  line("mean total power", "total_power_mean_W", 1e3, "mW");
  line("elastic storage (negative work)", "elastic_storage_J_per_cycle", 1e6, "uJ/cycle");
  line("aero power per muscle mass", "aero_power_W_per_kg_muscle", 1, "W/kg");
  line("Rankine-Froude efficiency", "rankine_froude_efficiency", 1, "");
  line("mean tip velocity 2 Phi f R", "tip_velocity_mean_m_s", 1, "m/s");
  line("Reynolds number (u_tip c / nu)", "reynolds_number", 1, "");
  line("peak horizontal inertial force (wing)", "peak_horizontal_inertial_force_N", 1e3, "mN");
  // passive feathering hinge (seed 000)
  line("hinge stiffness k_eta", "hinge_stiffness_N_m_per_rad", 1, "N m/rad");
  line("cycles until periodic", "hinge_cycles_to_periodic", 1, "");
  line("feathering amplitude (rigid program)", "feathering_amplitude_rigid_deg", 1, "deg");
  line("feathering amplitude (passive)", "feathering_amplitude_deg", 1, "deg");
  line("mean feathering angle (passive)", "feathering_mean_deg", 1, "deg");
  line("efficiency F_z / P_total", "efficiency_N_per_W", 1, "N/W");
  line("C_z,e minimum after the impulse", "disturbance_cz_min", 1, "");
  line("C_z,e maximum after the impulse", "disturbance_cz_max", 1, "");
  line("recovery to within the band", "disturbance_recovery_wingbeats", 1, "wingbeats");
  // spanwise bending (seed 002)
  line("peak normal inertial force (wing)", "bending_peak_normal_inertial_force_N", 1e3, "mN");
  line("root moment, downstroke acceleration", "bending_root_moment_accel_down_N_m", 1e6, "uN m");
  line("max tip deflection, downstroke", "bending_max_tip_deflection_down_deg", 1, "deg");
  line("max elastic energy, downstroke", "bending_max_epe_down_J", 1e6, "uJ");
  line("deformation power", "bending_deformation_power_W", 1e6, "uW");
  // chordwise beam (seed 001 eq. A3)
  line("chord f / f1", "chordwise_frequency_ratio", 1, "");
  line("cycles until periodic", "chordwise_cycles_to_periodic", 1, "");
  line("passive pitch amplitude", "chordwise_passive_pitch_amplitude_deg", 1, "deg");
  line("max trailing-edge deflection / chord", "chordwise_te_deflection_max_over_chord", 1, "");
}

} // namespace wb
