#include "study/cycle_series.hpp"

#include "energetics/power.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

namespace wb {
namespace {

// Column layout of the time series (last cycle). Forces: air on both wings, global frame.
enum Col : std::size_t {
  kT,
  kPhi,
  kTheta,
  kEta,
  kAoa,
  kFx,
  kFy,
  kFz,
  kFzTrans,
  kFzRot,
  kFzAdded,
  kFzMagnus,
  kFxBody,
  kFzBody,
  kFinX,
  kFinY,
  kFinZ,
  kMy, // aerodynamic pitch moment about the body centre of mass, nose up positive (= -M_y, y left)
  kPaero,
  kPiner,
  kPtotal,
  kFinStroke,
  kFihA2,
  kFihA3,
  kFivA4,
  kFzRight,
  kFzLeft,
  kTipSpeed,
  kFnAero,
  kFnAdded,
  kFnMagnus,
  kFnInertial,
  kMx,
  kMz,
  kMyBody,
  kFxStroke,
  kFzStroke,
  kMhingeRx,
  kMhingeRy,
  kMhingeRz,
  kFxRight,
  kFyRight,
  kMinPitch,
  kMinHingeRx,
  kMinHingeRy,
  kMinHingeRz,
  kNumCols
};

const char *kNames[kNumCols] = {"t_s",
                                "phi_deg",
                                "theta_deg",
                                "eta_deg",
                                "aoa_r2_deg",
                                "force_x_N",
                                "force_y_N",
                                "force_z_N",
                                "force_z_translational_N",
                                "force_z_rotational_N",
                                "force_z_added_mass_N",
                                "force_z_magnus_N",
                                "force_body_x_N",
                                "force_body_z_N",
                                "inertial_force_x_N",
                                "inertial_force_y_N",
                                "inertial_force_z_N",
                                "pitch_moment_com_N_m",
                                "aero_power_W",
                                "inertial_power_W",
                                "total_power_W",
                                "right_inertial_force_stroke_N",
                                "right_inertial_force_A2_N",
                                "right_inertial_force_A3_N",
                                "right_inertial_force_A4_N",
                                "right_force_z_N",
                                "left_force_z_N",
                                "right_tip_speed_m_s",
                                "right_normal_aero_force_N",
                                "right_normal_added_mass_force_N",
                                "right_normal_magnus_force_N",
                                "right_normal_inertial_force_N",
                                "roll_moment_com_N_m",
                                "yaw_moment_com_N_m",
                                "pitch_moment_com_body_N_m",
                                "force_stroke_x_N",
                                "force_stroke_z_N",
                                "right_aero_moment_hinge_x_N_m",
                                "right_aero_moment_hinge_y_N_m",
                                "right_aero_moment_hinge_z_N_m",
                                "right_force_x_N",
                                "right_force_y_N",
                                "inertial_pitch_moment_com_N_m",
                                "right_inertial_moment_hinge_x_N_m",
                                "right_inertial_moment_hinge_y_N_m",
                                "right_inertial_moment_hinge_z_N_m"};
const char *kUnits[kNumCols] = {"s", "deg", "deg", "deg", "deg", "N",  "N", "N",   "N",   "N",
                                "N", "N",   "N",   "N",   "N",   "N",  "N", "N m", "W",   "W",
                                "W", "N",   "N",   "N",   "N",   "N",  "N", "m/s", "N",   "N",
                                "N", "N",   "N m", "N m", "N m", "N",  "N", "N m", "N m", "N m",
                                "N", "N",   "N m", "N m", "N m", "N m"};

} // namespace

std::size_t add_column(TimeSeries &ts, const std::string &name, const std::string &unit,
                       std::size_t rows) {
  ts.names.push_back(name);
  ts.units.push_back(unit);
  ts.columns.emplace_back(rows, 0.0);
  return ts.columns.size() - 1;
}

std::size_t add_standard_columns(TimeSeries &ts, std::size_t rows) {
  const std::size_t first = ts.columns.size();
  for (std::size_t c = 0; c < kNumCols; ++c)
    add_column(ts, kNames[c], kUnits[c], rows);
  return first;
}

void record_standard_row(TimeSeries &ts, std::size_t first, std::size_t row,
                         const WingState (&wss)[2], const WingLoads (&lds)[2], Real R) {
  auto C = [&](Col c) -> Real & { return ts.columns[first + c][row]; };
  Vec3 F = Vec3::Zero(), Ftr = Vec3::Zero(), Frot = Vec3::Zero(), Fam = Vec3::Zero(),
       Fmg = Vec3::Zero(), Fin = Vec3::Zero(), Mcom = Vec3::Zero(), Micom = Vec3::Zero();
  Real Pa = 0, Pi = 0;
  for (int side = 0; side < 2; ++side) {
    const WingState &ws = wss[side];
    const WingLoads &ld = lds[side];
    F += ld.f_aero;
    Ftr += ld.f_trans;
    Frot += ld.f_rot;
    Fam += ld.f_added_mass;
    Fmg += ld.f_magnus;
    Fin += ld.f_inertial;
    Mcom += ld.m_aero_hinge + (ws.hinge_pos - ws.body_pos).cross(ld.f_aero);
    Micom += ld.m_inertial_hinge + (ws.hinge_pos - ws.body_pos).cross(ld.f_inertial);
    Pa += ld.p_aero_W;
    Pi += ld.p_inertial_W;
  }
  const WingState &ws = wss[0];
  const WingLoads &ld = lds[0];
  C(kT) = ws.t_s;
  C(kPhi) = ws.phi.v * kRadToDeg;
  C(kTheta) = ws.theta.v * kRadToDeg;
  C(kEta) = ws.eta.v * kRadToDeg;
  C(kAoa) = ld.aoa_rep_rad * kRadToDeg;
  C(kFinStroke) = ld.f_inertial_stroke_N;
  C(kFihA2) = ld.f_ih_A2_N;
  C(kFihA3) = ld.f_ih_A3_N;
  C(kFivA4) = ld.f_iv_A4_N;
  C(kTipSpeed) = ws.omega_flap.cross(R * ws.e_s).norm();
  // components normal to the wing surface, positive on the dorsal side (seed 002 A6-A8)
  C(kFnAero) = (ld.f_trans + ld.f_rot + ld.f_added_mass).dot(ws.e_n);
  C(kFnAdded) = ld.f_added_mass.dot(ws.e_n);
  C(kFnMagnus) = ld.f_magnus.dot(ws.e_n);
  C(kFnInertial) = ld.f_inertial.dot(ws.e_n);
  C(kFxRight) = ld.f_aero.x();
  C(kFyRight) = ld.f_aero.y();
  C(kMinHingeRx) = ld.m_inertial_hinge.x();
  C(kMinHingeRy) = ld.m_inertial_hinge.y();
  C(kMinHingeRz) = ld.m_inertial_hinge.z();
  C(kMhingeRx) = ld.m_aero_hinge.x();
  C(kMhingeRy) = ld.m_aero_hinge.y();
  C(kMhingeRz) = ld.m_aero_hinge.z();
  C(kFx) = F.x();
  C(kFy) = F.y();
  C(kFz) = F.z();
  C(kFzTrans) = Ftr.z();
  C(kFzRot) = Frot.z();
  C(kFzAdded) = Fam.z();
  C(kFzMagnus) = Fmg.z();
  const Vec3 Fb = ws.R_GB.transpose() * F;
  C(kFxBody) = Fb.x();
  C(kFzBody) = Fb.z();
  C(kFinX) = Fin.x();
  C(kFinY) = Fin.y();
  C(kFinZ) = Fin.z();
  C(kMy) = -Mcom.y();
  C(kMx) = Mcom.x();
  C(kMinPitch) = -Micom.y(); // moment the wings' inertia needs, nose up positive
  C(kMz) = Mcom.z();
  C(kMyBody) = -(ws.R_GB.transpose() * Mcom).y();
  const Vec3 Fs = ws.R_GS.transpose() * F;
  C(kFxStroke) = Fs.x();
  C(kFzStroke) = Fs.z();
  C(kPaero) = Pa;
  C(kPiner) = Pi;
  C(kPtotal) = Pa + Pi;
  C(kFzRight) = lds[0].f_aero.z();
  C(kFzLeft) = lds[1].f_aero.z();
}

Real stroke_amplitude_rad(const RunConfig &cfg) {
  const Real T = 1.0 / cfg.frequency_hz;
  Real lo = 1e300, hi = -1e300;
  for (int i = 0; i < 2000; ++i) {
    const Real v = cfg.angles.phi->eval(i * T / 2000).v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return hi - lo;
}

Real PeriodicityCheck::end_cycle() {
  Real change = std::numeric_limits<Real>::infinity();
  if (++cycles_ > 1) {
    change = 0;
    for (std::size_t s = 0; s < now_.size(); ++s)
      for (std::size_t i = 0; i < now_[s].size(); ++i)
        change = std::max(change, std::abs(now_[s][i] - prev_[s][i]));
  }
  std::swap(now_, prev_);
  return change;
}

RunResult &finish_run(RunResult &res, Json summary, std::chrono::steady_clock::time_point t0,
                      const RunControl &control) {
  if (!summary_finite(summary, res.error)) {
    res.status = RunStatus::kFailed;
    return res;
  }
  res.summary = std::move(summary);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (control.progress)
    control.progress(1.0, "done");
  return res;
}

bool summary_finite(const Json &s, std::string &why) {
  for (auto it = s.begin(); it != s.end(); ++it)
    if (it->is_number_float() && !std::isfinite(it->get<double>())) {
      why = "summary value " + it.key() + " is not finite";
      return false;
    }
  return true;
}

Json standard_summary(const RunConfig &cfg, const TimeSeries &ts, std::size_t first,
                      Real amplitude_rad) {
  const Real T = 1.0 / cfg.frequency_hz, R = cfg.insect.wing.length_m;
  const int steps = static_cast<int>(ts.rows());
  // ---- cycle means and energetics over the last cycle ----
  auto col = [&](Col c) { return std::span<const Real>(ts.columns[first + c]); };
  auto peak_abs = [&](Col c) {
    Real m = 0;
    for (Real v : ts.columns[first + c])
      m = std::max(m, std::abs(v));
    return m;
  };
  const Wing &wing = cfg.insect.wing;
  const Body &body = cfg.insect.body;
  const Real mb = body.mass_kg, mm = muscle_mass_kg(mb), g = kGravity_m_s2;
  const Real amp = amplitude_rad;
  const Real cbar = wing.mean_chord_m();
  const Real u_tip = tip_velocity_mean_m_s(amp, cfg.frequency_hz, R);
  const Real u_inf = (cfg.body.wind_m_s - cfg.body.velocity_m_s).norm();
  const PowerParts pa = power_parts(col(kPaero), T), pi = power_parts(col(kPiner), T),
                   pt = power_parts(col(kPtotal), T);
  const Real Fz = mean_of(col(kFz));
  const Real rho = cfg.aero.air_density_kg_m3;
  const Real A0 = amplitude_rad * R * R; // both wings, 2 x 0.5 Phi R^2, seed 004 eq. S8
  const Real Pind = induced_power_W(Fz, rho, A0);

  Json s;
  s["vertical_force_mean_N"] = Fz;
  s["horizontal_force_mean_N"] = mean_of(col(kFx));
  s["side_force_mean_N"] = mean_of(col(kFy));
  s["vertical_force_translational_mean_N"] = mean_of(col(kFzTrans));
  s["vertical_force_rotational_mean_N"] = mean_of(col(kFzRot));
  s["vertical_force_added_mass_mean_N"] = mean_of(col(kFzAdded));
  s["vertical_force_magnus_mean_N"] = mean_of(col(kFzMagnus));
  s["body_force_x_mean_N"] = mean_of(col(kFxBody));
  s["body_force_z_mean_N"] = mean_of(col(kFzBody));
  s["pitch_moment_mean_N_m"] = mean_of(col(kMy));
  s["inertial_pitch_moment_mean_N_m"] = mean_of(col(kMinPitch));
  s["weight_N"] = mb * g;
  s["vertical_force_over_weight"] = Fz / (mb * g);
  s["aero_power_mean_W"] = pa.mean_W;
  s["inertial_power_mean_W"] = pi.mean_W;
  s["total_power_mean_W"] = pt.mean_W;
  s["aero_power_positive_mean_W"] = pa.positive_mean_W;
  s["inertial_power_positive_mean_W"] = pi.positive_mean_W;
  s["total_power_positive_mean_W"] = pt.positive_mean_W;
  s["total_power_negative_mean_W"] = pt.negative_mean_W;
  s["elastic_storage_J_per_cycle"] = -pt.negative_work_J;
  s["elastic_storage_W_per_kg"] = -pt.negative_mean_W / mb;
  s["aero_power_W_per_kg_body"] = pa.mean_W / mb;
  s["total_power_W_per_kg_body"] = pt.mean_W / mb;
  s["aero_power_W_per_kg_muscle"] = pa.mean_W / mm;
  s["induced_power_W"] = Pind;
  s["induced_power_W_per_kg_muscle"] = Pind / mm;
  s["rankine_froude_efficiency"] = pa.mean_W > 0 ? Pind / pa.mean_W : 0.0;
  s["efficiency_N_per_W"] = pt.mean_W > 0 ? Fz / pt.mean_W : 0.0;
  s["stroke_amplitude_deg"] = amp * kRadToDeg;
  s["tip_velocity_mean_m_s"] = u_tip;
  s["tip_speed_mean_measured_m_s"] = mean_of(col(kTipSpeed));
  s["free_stream_speed_m_s"] = u_inf;
  s["reynolds_number"] = reynolds_number(u_tip, cbar, cfg.air_viscosity_m2_s);
  s["reynolds_number_cruise"] = reynolds_number(u_tip + u_inf, cbar, cfg.air_viscosity_m2_s);
  s["reynolds_number_forward"] = reynolds_number(u_inf, cbar, cfg.air_viscosity_m2_s);
  s["peak_horizontal_inertial_force_N"] = peak_abs(kFinStroke);
  s["peak_horizontal_translational_inertia_N"] = peak_abs(kFihA2);
  s["peak_vertical_inertial_force_A4_N"] = peak_abs(kFivA4);
  s["wing_mass_kg"] = wing.mass_kg();
  s["wing_area_m2"] = wing.area_m2();
  s["mean_chord_m"] = cbar;
  s["aspect_ratio"] = wing.aspect_ratio();
  s["r1_over_R"] = wing.radius_of_moment(1);
  s["r2_over_R"] = wing.radius_of_moment(2);
  s["r3_over_R"] = wing.radius_of_moment(3);
  s["frequency_hz"] = cfg.frequency_hz;
  s["blades"] = static_cast<int>(wing.blades.size());
  s["steps_per_cycle"] = steps;
  return s;
}

} // namespace wb
