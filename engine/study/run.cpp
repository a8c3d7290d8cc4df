#include "study/run.hpp"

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

bool finite(const Vec3 &v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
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
  for (std::size_t c = 0; c < kNumCols; ++c) {
    ts.names.emplace_back(kNames[c]);
    ts.units.emplace_back(kUnits[c]);
    ts.columns.emplace_back(static_cast<std::size_t>(steps), 0.0);
  }
  const Real R = cfg.insect.wing.length_m;
  const long long report_every = std::max<long long>(1, total / 100);

  // uniform induced velocity (momentum theory), iterated to agree with the mean force
  const bool induced_on = cfg.induced_velocity;
  Real amp_rad = 0;
  {
    Real lo = 1e300, hi = -1e300;
    for (int i = 0; i < 2000; ++i) {
      const Real v = cfg.angles.phi->eval(i * T / 2000).v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    amp_rad = hi - lo;
  }
  const Real disc_m2 =
      amp_rad * cfg.insect.wing.length_m * cfg.insect.wing.length_m; // 2 x 0.5 Phi R^2
  Vec3 induced = Vec3::Zero();
  int iteration = 0;
  auto time_loop = [&](const WingMotion &motion) -> bool {
    WingState ws;
    WingLoads ld;
    for (long long k = 0; k < total; ++k) {
      if (control.stop && control.stop->load(std::memory_order_relaxed)) {
        res.status = RunStatus::kCancelled;
        res.error = "cancelled at step " + std::to_string(k) + " of " + std::to_string(total);
        return false;
      }
      const Real t = static_cast<Real>(k) * dt;
      const bool record = k >= total - steps;
      const std::size_t row = static_cast<std::size_t>(k - (total - steps));
      Vec3 F = Vec3::Zero(), Ftr = Vec3::Zero(), Frot = Vec3::Zero(), Fam = Vec3::Zero(),
           Fmg = Vec3::Zero(), Fin = Vec3::Zero(), Mcom = Vec3::Zero(), Micom = Vec3::Zero();
      Real Pa = 0, Pi = 0, fzw[2] = {0, 0};
      for (int side = 0; side < 2; ++side) {
        motion.state(t, static_cast<Side>(side), ws);
        bem[side].evaluate(ws, ld);
        if (!finite(ld.f_aero) || !finite(ld.f_inertial) || !std::isfinite(ld.p_aero_W)) {
          res.status = RunStatus::kFailed;
          res.error = "non-finite force at t = " + std::to_string(t) + " s (step " +
                      std::to_string(k) + ", " + (side == 0 ? "right" : "left") + " wing)";
          return false;
        }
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
        fzw[side] = ld.f_aero.z();
        if (record && side == 0) {
          auto &C = ts.columns;
          C[kT][row] = t;
          C[kPhi][row] = ws.phi.v * kRadToDeg;
          C[kTheta][row] = ws.theta.v * kRadToDeg;
          C[kEta][row] = ws.eta.v * kRadToDeg;
          C[kAoa][row] = ld.aoa_rep_rad * kRadToDeg;
          C[kFinStroke][row] = ld.f_inertial_stroke_N;
          C[kFihA2][row] = ld.f_ih_A2_N;
          C[kFihA3][row] = ld.f_ih_A3_N;
          C[kFivA4][row] = ld.f_iv_A4_N;
          C[kTipSpeed][row] = ws.omega_flap.cross(R * ws.e_s).norm();
          // components normal to the wing surface, positive on the dorsal side (seed 002 A6-A8)
          C[kFnAero][row] = (ld.f_trans + ld.f_rot + ld.f_added_mass).dot(ws.e_n);
          C[kFnAdded][row] = ld.f_added_mass.dot(ws.e_n);
          C[kFnMagnus][row] = ld.f_magnus.dot(ws.e_n);
          C[kFnInertial][row] = ld.f_inertial.dot(ws.e_n);
          C[kFxRight][row] = ld.f_aero.x();
          C[kFyRight][row] = ld.f_aero.y();
          C[kMinHingeRx][row] = ld.m_inertial_hinge.x();
          C[kMinHingeRy][row] = ld.m_inertial_hinge.y();
          C[kMinHingeRz][row] = ld.m_inertial_hinge.z();
          C[kMhingeRx][row] = ld.m_aero_hinge.x();
          C[kMhingeRy][row] = ld.m_aero_hinge.y();
          C[kMhingeRz][row] = ld.m_aero_hinge.z();
        }
      }
      if (record) {
        auto &C = ts.columns;
        C[kFx][row] = F.x();
        C[kFy][row] = F.y();
        C[kFz][row] = F.z();
        C[kFzTrans][row] = Ftr.z();
        C[kFzRot][row] = Frot.z();
        C[kFzAdded][row] = Fam.z();
        C[kFzMagnus][row] = Fmg.z();
        const Vec3 Fb = ws.R_GB.transpose() * F;
        C[kFxBody][row] = Fb.x();
        C[kFzBody][row] = Fb.z();
        C[kFinX][row] = Fin.x();
        C[kFinY][row] = Fin.y();
        C[kFinZ][row] = Fin.z();
        C[kMy][row] = -Mcom.y();
        C[kMx][row] = Mcom.x();
        C[kMinPitch][row] = -Micom.y(); // moment the wings' inertia needs, nose up positive
        C[kMz][row] = Mcom.z();
        C[kMyBody][row] = -(ws.R_GB.transpose() * Mcom).y();
        const Vec3 Fs = ws.R_GS.transpose() * F;
        C[kFxStroke][row] = Fs.x();
        C[kFzStroke][row] = Fs.z();
        C[kPaero][row] = Pa;
        C[kPiner][row] = Pi;
        C[kPtotal][row] = Pa + Pi;
        C[kFzRight][row] = fzw[0];
        C[kFzLeft][row] = fzw[1];
      }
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
    const Vec3 Fbar(mean_of(ts.columns[kFx]), mean_of(ts.columns[kFy]), mean_of(ts.columns[kFz]));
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

  // ---- cycle means and energetics over the last cycle ----
  auto col = [&](Col c) { return std::span<const Real>(ts.columns[c]); };
  auto peak_abs = [&](Col c) {
    Real m = 0;
    for (Real v : ts.columns[c])
      m = std::max(m, std::abs(v));
    return m;
  };
  const Wing &wing = cfg.insect.wing;
  const Body &body = cfg.insect.body;
  const Real mb = body.mass_kg, mm = muscle_mass_kg(mb), g = kGravity_m_s2;
  const Real amp = amp_rad; // stroke amplitude from 2000 samples of the phi program
  const Real cbar = wing.mean_chord_m();
  const Real u_tip = tip_velocity_mean_m_s(amp, cfg.frequency_hz, R);
  const Real u_inf = (cfg.body.wind_m_s - cfg.body.velocity_m_s).norm();
  const PowerParts pa = power_parts(col(kPaero), T), pi = power_parts(col(kPiner), T),
                   pt = power_parts(col(kPtotal), T);
  const Real Fz = mean_of(col(kFz));
  const Real rho = cfg.aero.air_density_kg_m3;
  const Real A0 = disc_m2; // both wings, 2 x 0.5 Phi R^2, seed 004 eq. S8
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
  s["cycles"] = cycles;
  s["induced_velocity_m_s"] = induced.norm();
  s["induced_velocity_iterations"] = induced_on ? iteration : 0;
  for (auto it = s.begin(); it != s.end(); ++it)
    if (it->is_number_float() && !std::isfinite(it->get<double>())) {
      res.status = RunStatus::kFailed;
      res.error = "summary value " + it.key() + " is not finite";
      return res;
    }
  res.summary = std::move(s);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (control.progress)
    control.progress(1.0, "done");
  return res;
}

} // namespace wb
