#include "structure/bending_analysis.hpp"

#include "core/text.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace wb {
namespace {

std::string num(Real v) { return number_text(v); }

// weighted mean of v (or of |v|) with weights w
Real mean_over(const std::vector<Real> &v, const std::vector<Real> &w, bool absolute) {
  Real s = 0, n = 0;
  for (std::size_t k = 0; k < v.size(); ++k)
    if (w[k] > 0) {
      s += w[k] * (absolute ? std::abs(v[k]) : v[k]);
      n += w[k];
    }
  return n > 0 ? s / n : 0.0;
}

Real max_abs_over(const std::vector<Real> &v, const std::vector<Real> &w) {
  Real m = 0;
  for (std::size_t k = 0; k < v.size(); ++k)
    if (w[k] > 0)
      m = std::max(m, std::abs(v[k]));
  return m;
}

// the value of largest magnitude where w > 0, with its sign
Real extreme_over(const std::vector<Real> &v, const std::vector<Real> &w) {
  Real m = 0;
  for (std::size_t k = 0; k < v.size(); ++k)
    if (w[k] > 0 && std::abs(v[k]) > std::abs(m))
      m = v[k];
  return m;
}

bool finite_all(std::span<const Real> v) {
  for (const Real x : v)
    if (!std::isfinite(x))
      return false;
  return true;
}

struct SeriesField {
  const char *name, *unit;
  std::vector<Real> BendingSeries::*member;
};
const SeriesField kSeriesFields[] = {
    {"t_s", "s", &BendingSeries::t_s},
    {"phi_deg", "deg", &BendingSeries::phi_deg},
    {"eta_deg", "deg", &BendingSeries::eta_deg},
    {"phi_rate_rad_s", "rad/s", &BendingSeries::phi_rate_rad_s},
    {"normal_aero_force_N", "N", &BendingSeries::normal_aero_force_N},
    {"normal_inertial_force_N", "N", &BendingSeries::normal_inertial_force_N},
    {"normal_inertial_force_A7_N", "N", &BendingSeries::normal_inertial_force_A7_N},
    {"normal_magnus_force_N", "N", &BendingSeries::normal_magnus_force_N},
    {"normal_load_N", "N", &BendingSeries::normal_load_N},
    {"root_moment_N_m", "N m", &BendingSeries::root_moment_Nm},
    {"root_moment_aero_N_m", "N m", &BendingSeries::root_moment_aero_Nm},
    {"root_moment_inertial_N_m", "N m", &BendingSeries::root_moment_inertial_Nm},
    {"root_moment_magnus_N_m", "N m", &BendingSeries::root_moment_magnus_Nm},
    {"tip_deflection_m", "m", &BendingSeries::tip_deflection_m},
    {"tip_deflection_deg", "deg", &BendingSeries::tip_deflection_deg},
    {"tip_deflection_beam_m", "m", &BendingSeries::tip_deflection_beam_m},
    {"tip_deflection_beam_deg", "deg", &BendingSeries::tip_deflection_beam_deg},
    {"epe_J", "J", &BendingSeries::epe_J},
    {"strain_energy_beam_J", "J", &BendingSeries::strain_energy_beam_J},
    {"sed_mean_J_m3", "J/m^3", &BendingSeries::sed_mean_J_m3},
    {"sed_max_J_m3", "J/m^3", &BendingSeries::sed_max_J_m3},
    {"inertial_power_W", "W", &BendingSeries::inertial_power_W},
    {"aero_power_W", "W", &BendingSeries::aero_power_W}};

} // namespace

std::vector<BendingColumn> BendingSeries::columns() const {
  std::vector<BendingColumn> c;
  for (const auto &f : kSeriesFields)
    c.push_back({f.name, f.unit, &(this->*f.member)});
  return c;
}

std::vector<BendingColumn> SpanwiseProfiles::columns() const {
  return {{"normal_aero_force_N", "N", &normal_aero_force_N},
          {"normal_inertial_force_N", "N", &normal_inertial_force_N},
          {"normal_magnus_force_N", "N", &normal_magnus_force_N},
          {"moment_N_m", "N m", &moment_Nm},
          {"moment_aero_N_m", "N m", &moment_aero_Nm},
          {"moment_inertial_N_m", "N m", &moment_inertial_Nm},
          {"moment_magnus_N_m", "N m", &moment_magnus_Nm},
          {"blade_deflection_m", "m", &blade_deflection_m},
          {"beam_deflection_m", "m", &beam_deflection_m},
          {"epe_J", "J", &epe_J},
          {"sed_J_m3", "J/m^3", &sed_J_m3},
          {"sed_of_mean_moment_J_m3", "J/m^3", &sed_of_mean_moment_J_m3}};
}

std::vector<std::pair<std::string, Real>> BendingSummary::entries() const {
  return {{"reversals_found", reversals_found ? 1.0 : 0.0},
          {"downstroke_start_cycle", downstroke_start_cycle},
          {"upstroke_start_cycle", upstroke_start_cycle},
          {"peak_normal_inertial_force_N", peak_normal_inertial_force_N},
          {"peak_normal_aero_force_N", peak_normal_aero_force_N},
          {"mean_abs_normal_inertial_force_N", mean_abs_normal_inertial_force_N},
          {"mean_abs_normal_aero_force_N", mean_abs_normal_aero_force_N},
          {"root_moment_accel_down_N_m", root_moment_accel_down_Nm},
          {"root_moment_decel_down_N_m", root_moment_decel_down_Nm},
          {"root_moment_accel_up_N_m", root_moment_accel_up_Nm},
          {"root_moment_decel_up_N_m", root_moment_decel_up_Nm},
          {"peak_root_moment_down_N_m", peak_root_moment_down_Nm},
          {"peak_root_moment_up_N_m", peak_root_moment_up_Nm},
          {"max_tip_deflection_down_deg", max_tip_deflection_down_deg},
          {"max_tip_deflection_up_deg", max_tip_deflection_up_deg},
          {"max_tip_deflection_beam_down_deg", max_tip_deflection_beam_down_deg},
          {"max_tip_deflection_beam_up_deg", max_tip_deflection_beam_up_deg},
          {"max_epe_down_J", max_epe_down_J},
          {"max_epe_up_J", max_epe_up_J},
          {"mean_epe_down_J", mean_epe_down_J},
          {"mean_epe_up_J", mean_epe_up_J},
          {"mean_epe_J", mean_epe_J},
          {"epe_decel_down_J", epe_decel_down_J},
          {"epe_decel_up_J", epe_decel_up_J},
          {"max_strain_energy_beam_J", max_strain_energy_beam_J},
          {"mean_strain_energy_beam_J", mean_strain_energy_beam_J},
          {"max_sed_J_m3", max_sed_J_m3},
          {"elastic_efficiency", elastic_efficiency},
          {"frequency_hz", frequency_hz},
          {"deformation_power_W", deformation_power_W},
          {"elastic_loss_power_W", elastic_loss_power_W},
          {"inertial_power_down_W", inertial_power_down_W},
          {"inertial_power_up_W", inertial_power_up_W},
          {"aero_power_down_W", aero_power_down_W},
          {"aero_power_up_W", aero_power_up_W},
          {"deformation_over_inertial_power", deformation_over_inertial_power},
          {"deformation_over_aero_power", deformation_over_aero_power}};
}

std::vector<Problem> bending_problems(const Wing &wing, Real frequency_hz,
                                      const BendingOptions &o) {
  std::vector<Problem> ps = o.stiffness.problems(wing.length_m);
  if (!(std::isfinite(frequency_hz) && frequency_hz > 0))
    ps.push_back({"/frequency_hz",
                  "the wingbeat frequency must be positive, got " + num(frequency_hz) + " Hz"});
  if (!(o.elastic_efficiency >= 0 && o.elastic_efficiency <= 1))
    ps.push_back({"/elastic_efficiency", "the elastic efficiency (seed 002 eq. 1) lies in [0, 1], "
                                         "got " +
                                             num(o.elastic_efficiency)});
  if (o.steps_per_cycle < 8 || o.steps_per_cycle > 100000)
    ps.push_back({"/steps_per_cycle", "steps per cycle must be in [8, 100000], got " +
                                          std::to_string(o.steps_per_cycle)});
  if (o.profile_bins < 1 || o.profile_bins > std::max(1, o.steps_per_cycle))
    ps.push_back({"/profile_bins", "profile bins must be in [1, steps_per_cycle], got " +
                                       std::to_string(o.profile_bins)});
  if (!(o.reversal_window_cycle > 0 && o.reversal_window_cycle <= 0.25))
    ps.push_back({"/reversal_window_cycle", "the reversal window must be in (0, 0.25] cycle, got " +
                                                num(o.reversal_window_cycle)});
  if (o.beam_points_per_blade < 1 || o.beam_points_per_blade > 1000)
    ps.push_back({"/beam_points_per_blade", "beam points per blade must be in [1, 1000], got " +
                                                std::to_string(o.beam_points_per_blade)});
  if (!o.thickness_m.empty() && o.thickness_m.size() != wing.blades.size())
    ps.push_back({"/thickness_m", "the thickness table has " +
                                      std::to_string(o.thickness_m.size()) + " entries for " +
                                      std::to_string(wing.blades.size()) + " blades"});
  for (std::size_t j = 0; j < wing.blades.size(); ++j)
    if (!(std::isfinite(wing.blades[j].mass_kg) && wing.blades[j].mass_kg >= 0))
      ps.push_back(
          {"/wing/blades/" + std::to_string(j) + "/mass_kg", "blade mass must be non-negative"});
  if (ps.empty() && (o.thickness_m.empty() || o.thickness_m.size() == wing.blades.size())) {
    const CantileverBlades b = make_cantilever(wing, o.stiffness, o.thickness_m);
    for (auto &p : cantilever_problems(b))
      ps.push_back(std::move(p));
  }
  return ps;
}

BendingResult analyze_spanwise_bending(const Wing &wing, const WingMotion &motion,
                                       const AeroOptions &aero, Real frequency_hz,
                                       const BendingOptions &o, const BendingControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  BendingResult res;
  res.problems = bending_problems(wing, frequency_hz, o);
  if (!res.problems.empty()) {
    res.status = BendingStatus::kInvalidInput;
    res.error = SimError::format(res.problems);
    return res;
  }

  // --- allocation: everything the loop touches ---------------------------------------------
  const CantileverBlades beam = make_cantilever(wing, o.stiffness, o.thickness_m);
  const std::size_t nb = beam.size();
  const int steps = o.steps_per_cycle;
  const std::size_t ns = static_cast<std::size_t>(steps);
  const Real T = 1 / frequency_hz, dt = T / steps, R = beam.length_m;
  BladeElementModel bem(wing, aero);
  BladeForces bf;
  bf.resize(nb);
  MomentAreaBeam exact(beam, o.stiffness, o.beam_points_per_blade);

  std::vector<Real> mass(nb), xi(nb); // blade mass, centre of mass towards the leading edge
  for (std::size_t j = 0; j < nb; ++j) {
    mass[j] = wing.blades[j].mass_kg;
    xi[j] = -wing.blades[j].com_offset_m;
  }
  // per-blade scratch of one step
  std::vector<Real> f_a(nb), f_i(nb), f_m(nb), f_load(nb), f_ih(nb), f_ah(nb), v_t(nb);
  std::vector<Real> m_tot(nb), m_a(nb), m_i(nb), m_m(nb), d_loc(nb), d_beam(nb), epe(nb), sed(nb);

  BendingSeries &S = res.series;
  for (const auto &f : kSeriesFields)
    (S.*f.member).assign(ns, 0.0);
  std::vector<Real> phi_acc(ns);

  const int nbins = o.profile_bins;
  SpanwiseBins b_fa(nbins, nb), b_fi(nbins, nb), b_fm(nbins, nb), b_m(nbins, nb), b_ma(nbins, nb),
      b_mi(nbins, nb), b_mm(nbins, nb), b_dl(nbins, nb), b_db(nbins, nb), b_epe(nbins, nb),
      b_sed(nbins, nb);
  const std::string progress_message = "spanwise bending";

  WingState ws;
  WingLoads ld;
  for (int k = 0; k < steps; ++k) {
    if (control.stop && control.stop->load(std::memory_order_relaxed)) {
      res.status = BendingStatus::kCancelled;
      res.error = "cancelled at step " + std::to_string(k) + " of " + std::to_string(steps);
      return res;
    }
    const std::size_t row = static_cast<std::size_t>(k);
    const Real t = k * dt;
    motion.state(t, o.side, ws);
    bem.evaluate(ws, ld, &bf);

    // stroke tangent (seed 002 "horizontal"), as in aero/blade_element.cpp
    Vec3 et = ws.hand * ws.R_GS.col(2).cross(ws.e_s);
    if (et.norm() > 0)
      et.normalize();
    for (std::size_t j = 0; j < nb; ++j) {
      const Real r = beam.r_m[j];
      const Vec3 a = ws.point_acceleration(r, xi[j]);
      f_i[j] = -mass[j] * a.dot(ws.e_n); // d'Alembert load of the blade's mass, dorsal +
      f_ih[j] = mass[j] * a.dot(et);     // force the root supplies along the stroke (A3)
      f_a[j] = bf.trans_n[j] + bf.rot_n[j] + bf.added_mass_n[j]; // A6 (A5 inside)
      f_m[j] = bf.magnus_n[j];                                   // A8
      f_load[j] = f_a[j] + f_i[j] + (o.magnus_in_load ? f_m[j] : 0.0);
      const Vec3 fa_vec = bf.aero_c[j] * ws.e_c + bf.aero_n[j] * ws.e_n;
      f_ah[j] = -fa_vec.dot(et); // the air's horizontal force against the motion (A14)
      v_t[j] = ws.omega_flap.cross(r * ws.e_s).dot(et); // phi' r
    }
    bending_moments_Nm(beam.r_m, beam.width_m, f_load, beam.station_m, m_tot);
    bending_moments_Nm(beam.r_m, beam.width_m, f_a, beam.station_m, m_a);
    bending_moments_Nm(beam.r_m, beam.width_m, f_i, beam.station_m, m_i);
    bending_moments_Nm(beam.r_m, beam.width_m, f_m, beam.station_m, m_m);
    Real epe_sum = 0, sed_sum = 0, sed_max = 0, fa_sum = 0, fi_sum = 0, fm_sum = 0, fl_sum = 0;
    for (std::size_t j = 0; j < nb; ++j) {
      d_loc[j] = blade_deflection_m(m_tot[j], beam.width_m[j], beam.ei_Nm2[j]);
      epe[j] = elastic_potential_energy_J(beam.ei_Nm2[j], d_loc[j], beam.width_m[j]);
      sed[j] = strain_energy_density_J_m3(m_tot[j], beam.ei_Nm2[j], beam.chord_m[j],
                                          beam.thickness_m[j]);
      epe_sum += epe[j];
      sed_sum += sed[j];
      sed_max = std::max(sed_max, sed[j]);
      fa_sum += f_a[j];
      fi_sum += f_i[j];
      fm_sum += f_m[j];
      fl_sum += f_load[j];
    }
    const MomentAreaBeam::Result ex = exact.solve(f_load, d_beam);
    const Real tip = tip_deflection_seed002_m(beam, m_tot);

    S.t_s[row] = t;
    S.phi_deg[row] = ws.phi.v * kRadToDeg;
    S.eta_deg[row] = ws.eta.v * kRadToDeg;
    S.phi_rate_rad_s[row] = ws.phi.d1;
    phi_acc[row] = ws.phi.d2;
    S.normal_aero_force_N[row] = fa_sum;
    S.normal_inertial_force_N[row] = fi_sum;
    S.normal_inertial_force_A7_N[row] =
        ld.f_iv_A4_N * std::cos(ws.eta.v) + ld.f_ih_A3_N * std::sin(ws.eta.v);
    S.normal_magnus_force_N[row] = fm_sum;
    S.normal_load_N[row] = fl_sum;
    auto root_of = [&](const std::vector<Real> &f) {
      return bending_moment_Nm(beam.r_m, beam.width_m, f, 0.0);
    };
    S.root_moment_Nm[row] = root_of(f_load);
    S.root_moment_aero_Nm[row] = root_of(f_a);
    S.root_moment_inertial_Nm[row] = root_of(f_i);
    S.root_moment_magnus_Nm[row] = root_of(f_m);
    S.tip_deflection_m[row] = tip;
    S.tip_deflection_deg[row] = tip_deflection_angle_deg(tip, R);
    S.tip_deflection_beam_m[row] = ex.tip_deflection_m;
    S.tip_deflection_beam_deg[row] = tip_deflection_angle_deg(ex.tip_deflection_m, R);
    S.epe_J[row] = epe_sum;
    S.strain_energy_beam_J[row] = ex.strain_energy_J;
    S.sed_mean_J_m3[row] = sed_sum / static_cast<Real>(nb);
    S.sed_max_J_m3[row] = sed_max;
    S.inertial_power_W[row] = blade_power_W(f_ih, v_t);
    S.aero_power_W[row] = blade_power_W(f_ah, v_t);

    if (!std::isfinite(S.root_moment_Nm[row]) || !std::isfinite(tip) ||
        !std::isfinite(ex.tip_deflection_m) || !std::isfinite(epe_sum) || !finite_all(f_load)) {
      res.status = BendingStatus::kFailed;
      res.error = "non-finite bending load or moment at t = " + num(t) + " s (step " +
                  std::to_string(k) + ")";
      return res;
    }

    // a sample on a bin edge counts half to each neighbour (trapezoids when the bins hold
    // whole numbers of steps)
    const long long kb = static_cast<long long>(k) * nbins;
    const bool edge = kb % steps == 0;
    const int bin = edge ? static_cast<int>(kb / steps) % nbins
                         : SpanwiseBins::bin_of(static_cast<Real>(k) / steps, nbins);
    for (int part = 0; part < (edge ? 2 : 1); ++part) {
      const int b = part == 0 ? bin : (bin + nbins - 1) % nbins;
      const Real w = edge ? 0.5 : 1.0;
      b_fa.add(b, f_a, w);
      b_fi.add(b, f_i, w);
      b_fm.add(b, f_m, w);
      b_m.add(b, m_tot, w);
      b_ma.add(b, m_a, w);
      b_mi.add(b, m_i, w);
      b_mm.add(b, m_m, w);
      b_dl.add(b, d_loc, w);
      b_db.add(b, d_beam, w);
      b_epe.add(b, epe, w);
      b_sed.add(b, sed, w);
    }
    if (control.progress)
      control.progress(static_cast<double>(k + 1) / steps, progress_message);
  }

  // --- half strokes and windows ---------------------------------------------------------------
  // sign of phi' (of phi'' where phi' = 0: the half stroke that starts there)
  std::vector<int> sgn(ns);
  for (std::size_t k = 0; k < ns; ++k) {
    const Real v = S.phi_rate_rad_s[k] != 0 ? S.phi_rate_rad_s[k] : phi_acc[k];
    sgn[k] = v > 0 ? 1 : (v < 0 ? -1 : 0);
  }
  std::size_t kd = 0, ku = ns / 2;
  bool found_d = false, found_u = false;
  for (std::size_t k = 0; k < ns; ++k) {
    const int prev = sgn[(k + ns - 1) % ns];
    if (!found_d && prev <= 0 && sgn[k] > 0) {
      kd = k;
      found_d = true;
    }
    if (!found_u && prev >= 0 && sgn[k] < 0) {
      ku = k;
      found_u = true;
    }
  }
  BendingSummary &sm = res.summary;
  sm.reversals_found = found_d && found_u;
  // quadrature weights of the windows and half strokes: trapezoids over [start, end], both
  // reversal samples with half weight, so that a window mean is second order in dt even
  // where a peak sits on its edge (the stroke reversal)
  std::vector<Real> down(ns, 0.0), up(ns, 0.0), acc_d(ns, 0.0), dec_d(ns, 0.0), acc_u(ns, 0.0),
      dec_u(ns, 0.0);
  std::vector<Real> down_m(ns, 0.0), up_m(ns, 0.0); // [start, end) masks for the extremes
  const std::size_t win = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(o.reversal_window_cycle * steps)));
  auto span_weights = [&](std::vector<Real> &w, std::size_t from, std::size_t len) {
    for (std::size_t i = 0; i <= len; ++i)
      w[(from + i) % ns] += (i == 0 || i == len) ? 0.5 : 1.0;
  };
  if (sm.reversals_found) {
    const std::size_t len_d = (ku + ns - kd) % ns, len_u = ns - len_d;
    span_weights(down, kd, len_d);
    span_weights(up, ku, len_u);
    for (std::size_t i = 0; i < ns; ++i)
      ((i + ns - kd) % ns < len_d ? down_m : up_m)[i] = 1.0;
    const std::size_t wd = std::min(win, len_d), wu = std::min(win, len_u);
    span_weights(acc_d, kd, wd);
    span_weights(dec_d, ku + ns - wd, wd);
    span_weights(acc_u, ku, wu);
    span_weights(dec_u, kd + ns - wu, wu);
  } else {
    for (std::size_t i = 0; i < ns; ++i) {
      down[i] = down_m[i] = sgn[i] >= 0 ? 1.0 : 0.0;
      up[i] = up_m[i] = 1.0 - down[i];
    }
  }
  sm.downstroke_start_cycle = static_cast<Real>(kd) / steps;
  sm.upstroke_start_cycle = static_cast<Real>(ku) / steps;

  const std::vector<Real> all(ns, 1.0);
  sm.peak_normal_inertial_force_N = max_abs_over(S.normal_inertial_force_N, all);
  sm.peak_normal_aero_force_N = max_abs_over(S.normal_aero_force_N, all);
  sm.mean_abs_normal_inertial_force_N = mean_over(S.normal_inertial_force_N, all, true);
  sm.mean_abs_normal_aero_force_N = mean_over(S.normal_aero_force_N, all, true);
  sm.root_moment_accel_down_Nm = mean_over(S.root_moment_Nm, acc_d, false);
  sm.root_moment_decel_down_Nm = mean_over(S.root_moment_Nm, dec_d, false);
  sm.root_moment_accel_up_Nm = mean_over(S.root_moment_Nm, acc_u, false);
  sm.root_moment_decel_up_Nm = mean_over(S.root_moment_Nm, dec_u, false);
  sm.peak_root_moment_down_Nm = extreme_over(S.root_moment_Nm, down_m);
  sm.peak_root_moment_up_Nm = extreme_over(S.root_moment_Nm, up_m);
  sm.max_tip_deflection_down_deg = max_abs_over(S.tip_deflection_deg, down_m);
  sm.max_tip_deflection_up_deg = max_abs_over(S.tip_deflection_deg, up_m);
  sm.max_tip_deflection_beam_down_deg = max_abs_over(S.tip_deflection_beam_deg, down_m);
  sm.max_tip_deflection_beam_up_deg = max_abs_over(S.tip_deflection_beam_deg, up_m);
  sm.max_epe_down_J = max_abs_over(S.epe_J, down_m);
  sm.max_epe_up_J = max_abs_over(S.epe_J, up_m);
  sm.mean_epe_down_J = mean_over(S.epe_J, down, false);
  sm.mean_epe_up_J = mean_over(S.epe_J, up, false);
  sm.mean_epe_J = mean_over(S.epe_J, all, false);
  sm.epe_decel_down_J = mean_over(S.epe_J, dec_d, false);
  sm.epe_decel_up_J = mean_over(S.epe_J, dec_u, false);
  sm.max_strain_energy_beam_J = max_abs_over(S.strain_energy_beam_J, all);
  sm.mean_strain_energy_beam_J = mean_over(S.strain_energy_beam_J, all, false);
  sm.max_sed_J_m3 = max_abs_over(S.sed_max_J_m3, all);
  sm.elastic_efficiency = o.elastic_efficiency;
  sm.frequency_hz = frequency_hz;
  sm.deformation_power_W = deformation_power_W(sm.mean_epe_J, frequency_hz, o.elastic_efficiency);
  sm.elastic_loss_power_W = elastic_loss_power_W(sm.mean_epe_J, frequency_hz, o.elastic_efficiency);
  sm.inertial_power_down_W = mean_over(S.inertial_power_W, down, true);
  sm.inertial_power_up_W = mean_over(S.inertial_power_W, up, true);
  sm.aero_power_down_W = mean_over(S.aero_power_W, down, false);
  sm.aero_power_up_W = mean_over(S.aero_power_W, up, false);
  const Real pi_mean = 0.5 * (sm.inertial_power_down_W + sm.inertial_power_up_W);
  const Real pa_mean = 0.5 * (sm.aero_power_down_W + sm.aero_power_up_W);
  sm.deformation_over_inertial_power = pi_mean != 0 ? sm.deformation_power_W / pi_mean : 0.0;
  sm.deformation_over_aero_power = pa_mean != 0 ? sm.deformation_power_W / pa_mean : 0.0;

  // --- profiles --------------------------------------------------------------------------------
  SpanwiseProfiles &P = res.profiles;
  P.bins = nbins;
  for (int b = 0; b < nbins; ++b)
    P.bin_start_cycle.push_back(static_cast<Real>(b) / nbins);
  P.r_m = beam.r_m;
  P.station_m = beam.station_m;
  P.ei_Nm2 = beam.ei_Nm2;
  P.thickness_m = beam.thickness_m;
  P.normal_aero_force_N = b_fa.means();
  P.normal_inertial_force_N = b_fi.means();
  P.normal_magnus_force_N = b_fm.means();
  P.moment_Nm = b_m.means();
  P.moment_aero_Nm = b_ma.means();
  P.moment_inertial_Nm = b_mi.means();
  P.moment_magnus_Nm = b_mm.means();
  P.blade_deflection_m = b_dl.means();
  P.beam_deflection_m = b_db.means();
  P.epe_J = b_epe.means();
  P.sed_J_m3 = b_sed.means();
  P.sed_of_mean_moment_J_m3.resize(P.moment_Nm.size());
  for (std::size_t k = 0; k < P.moment_Nm.size(); ++k) {
    const std::size_t j = k % nb;
    P.sed_of_mean_moment_J_m3[k] = strain_energy_density_J_m3(P.moment_Nm[k], beam.ei_Nm2[j],
                                                              beam.chord_m[j], beam.thickness_m[j]);
  }

  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

} // namespace wb
