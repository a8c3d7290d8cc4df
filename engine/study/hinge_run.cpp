#include "study/hinge_run.hpp"

#include "energetics/power.hpp"
#include "study/cycle_series.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace wb {

std::vector<Real> normalised_vertical_force(const std::vector<Real> &fz,
                                            const std::vector<Real> &before, int steps,
                                            Real fz_ref) {
  const long long n = static_cast<long long>(fz.size()), h = steps / 2;
  std::vector<Real> out(fz.size(), std::numeric_limits<Real>::quiet_NaN());
  auto at = [&](long long i) {
    return i >= 0 ? fz[static_cast<std::size_t>(i)]
                  : before[static_cast<std::size_t>(((i % steps) + steps) % steps)];
  };
  // running sum over the window [k - h, k - h + steps)
  Real sum = 0;
  for (long long i = -h; i < steps - h; ++i)
    sum += at(i);
  for (long long k = 0; k + steps - h <= n; ++k) {
    out[static_cast<std::size_t>(k)] = sum / steps / fz_ref; // seed 000 eq. 16
    if (k + steps - h < n)
      sum += at(k + steps - h) - at(k - h);
  }
  return out;
}

namespace {

// the hinge columns beside the standard ones
struct HingeColumns {
  std::size_t eta_rigid, eta_left, eta_rate, spring_torque, aero_torque, motor_torque, energy,
      spring_power;
  HingeColumns(TimeSeries &ts, std::size_t rows)
      : eta_rigid(add_column(ts, "eta_rigid_deg", "deg", rows)),
        eta_left(add_column(ts, "left_eta_deg", "deg", rows)),
        eta_rate(add_column(ts, "right_eta_rate_deg_s", "deg/s", rows)),
        spring_torque(add_column(ts, "right_hinge_torque_N_m", "N m", rows)),
        aero_torque(add_column(ts, "right_hinge_aero_torque_N_m", "N m", rows)),
        motor_torque(add_column(ts, "right_hinge_motor_torque_N_m", "N m", rows)),
        energy(add_column(ts, "hinge_elastic_energy_J", "J", rows)),
        spring_power(add_column(ts, "hinge_power_W", "W", rows)) {}
  void record(TimeSeries &ts, std::size_t row, const FeatheringHinge &h) const {
    auto &C = ts.columns;
    const Side R = Side::kRight, L = Side::kLeft;
    C[eta_rigid][row] = h.rigid_eta(h.time_s()).v * kRadToDeg;
    C[eta_left][row] = h.eta(L).v * kRadToDeg;
    C[eta_rate][row] = h.eta(R).d1 * kRadToDeg;
    C[spring_torque][row] = h.spring_torque_Nm(R);
    C[aero_torque][row] = h.aero_torque_Nm(R);
    C[motor_torque][row] = h.motor_torque_Nm(R);
    C[energy][row] = h.elastic_energy_J(R) + h.elastic_energy_J(L);
    C[spring_power][row] =
        h.spring_torque_Nm(R) * h.eta(R).d1 + h.spring_torque_Nm(L) * h.eta(L).d1;
  }
};

void record_step(TimeSeries &ts, std::size_t first, const HingeColumns &hc, std::size_t row,
                 const FeatheringHinge &h, Real R) {
  const WingState ws[2] = {h.state(Side::kRight), h.state(Side::kLeft)};
  const WingLoads ld[2] = {h.loads(Side::kRight), h.loads(Side::kLeft)};
  record_standard_row(ts, first, row, ws, ld, R);
  hc.record(ts, row, h);
}

Real max_of(const std::vector<Real> &v) { return *std::max_element(v.begin(), v.end()); }
Real min_of(const std::vector<Real> &v) { return *std::min_element(v.begin(), v.end()); }

} // namespace

RunResult run_feathering_hinge(const RunConfig &cfg, const RunControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult res;
  const HingeConfig &hcfg = cfg.hinge;
  const DisturbanceConfig &dcfg = cfg.disturbance;
  const int steps = cfg.sim.steps_per_cycle;
  const Real T = 1.0 / cfg.frequency_hz, dt = T / steps, R = cfg.insect.wing.length_m;
  const std::size_t rows = static_cast<std::size_t>(steps);
  auto fail = [&](RunStatus st, const std::string &why) {
    res.status = st;
    res.error = why;
    return res;
  };

  FeatheringHinge hinge(cfg.insect.wing, cfg.angles, cfg.body, cfg.insect.body.hinge_right_m,
                        cfg.aero, hcfg.options, cfg.frequency_hz, dt);
  if (!hinge.start(0.0))
    return fail(RunStatus::kFailed, hinge.failure());

  TimeSeries cycle; // the latest complete cycle
  const std::size_t first = add_standard_columns(cycle, rows);
  const HingeColumns hcols(cycle, rows);
  PeriodicityCheck periodicity(2, rows); // eta of both wings
  const bool disturbed = dcfg.enabled;
  const double phase_share = disturbed ? 0.5 : 1.0; // progress share of the periodic phase
  long long balance_evals = 0, steps_done = 0;
  int cycles_done = 0;
  Real change = std::numeric_limits<Real>::infinity();
  bool periodic = false;
  auto cancelled = [&] { return control.stop && control.stop->load(std::memory_order_relaxed); };
  while (cycles_done < hcfg.max_cycles) {
    for (int k = 0; k < steps; ++k) {
      if (cancelled())
        return fail(RunStatus::kCancelled,
                    "cancelled in cycle " + std::to_string(cycles_done + 1) + " of the hinge run");
      const std::size_t row = static_cast<std::size_t>(k);
      record_step(cycle, first, hcols, row, hinge, R);
      periodicity.record(0, row, hinge.eta(Side::kRight).v);
      periodicity.record(1, row, hinge.eta(Side::kLeft).v);
      if (!hinge.step())
        return fail(RunStatus::kFailed, hinge.failure());
      balance_evals += hinge.last_iterations();
      ++steps_done;
    }
    change = periodicity.end_cycle();
    cycles_done = periodicity.cycles();
    if (control.progress)
      control.progress(
          phase_share *
              std::min(0.99, static_cast<double>(cycles_done) / std::max(hcfg.min_cycles, 10)),
          "hinge cycle " + std::to_string(cycles_done) +
              (cycles_done > 1 ? ", eta change " + std::to_string(change * kRadToDeg) + " deg"
                               : std::string()));
    if (cycles_done >= hcfg.min_cycles && change < hcfg.periodic_tolerance_rad) {
      periodic = true;
      break;
    }
  }
  if (!periodic)
    return fail(RunStatus::kFailed,
                "the feathering motion is not periodic after " + std::to_string(cycles_done) +
                    " cycles (last cycle-to-cycle change " + std::to_string(change * kRadToDeg) +
                    " deg, tolerance " + std::to_string(hcfg.periodic_tolerance_rad * kRadToDeg) +
                    " deg): raise /hinge/max_cycles, add damping or check the stiffness");

  // ---- summary of the periodic cycle ----
  const Real amp = stroke_amplitude_rad(cfg);
  Json s = standard_summary(cfg, cycle, first, amp);
  const std::vector<Real> &eta = cycle.column("eta_deg"), &eta_r = cycle.column("eta_rigid_deg");
  Real rms = 0;
  for (std::size_t i = 0; i < rows; ++i)
    rms += (eta[i] - eta_r[i]) * (eta[i] - eta_r[i]);
  rms = std::sqrt(rms / static_cast<Real>(rows));
  const PowerParts spring = power_parts(cycle.column("hinge_power_W"), T);
  const HingeOptions &o = hcfg.options;
  s["cycles"] = cycles_done;
  s["hinge_cycles_to_periodic"] = cycles_done;
  s["hinge_periodic_change_deg"] = change * kRadToDeg;
  s["hinge_stiffness_N_m_per_rad"] = o.stiffness_Nm_per_rad;
  s["hinge_stiffness_base_N_m_per_rad"] = hcfg.stiffness_base_Nm_per_rad;
  s["hinge_stiffness_combes_daniel_N_m_per_rad"] =
      combes_daniel_k_eta_Nm(cfg.insect.wing.mean_chord_m());
  s["hinge_stiffness_factor"] = hcfg.stiffness_factor;
  s["hinge_rest_angle_deg"] = o.rest_angle_rad * kRadToDeg;
  s["hinge_damping_N_m_s_per_rad"] = o.damping_Nms_per_rad;
  s["hinge_coupling_tight"] = o.coupling == HingeOptions::Coupling::kTight ? 1 : 0;
  s["hinge_balance_evaluations_per_step"] =
      static_cast<double>(balance_evals) / static_cast<double>(2 * steps_done);
  s["hinge_aero_evaluations_per_step"] =
      static_cast<double>(hinge.aero_evaluations()) / static_cast<double>(2 * steps_done);
  s["feathering_amplitude_deg"] = 0.5 * (max_of(eta) - min_of(eta));
  s["feathering_mean_deg"] = mean_of(eta);
  s["feathering_amplitude_rigid_deg"] = 0.5 * (max_of(eta_r) - min_of(eta_r));
  s["feathering_mean_rigid_deg"] = mean_of(eta_r);
  s["feathering_rms_difference_from_rigid_deg"] = rms;
  s["hinge_elastic_energy_max_J"] = max_of(cycle.column("hinge_elastic_energy_J"));
  s["hinge_energy_released_J_per_cycle"] = spring.positive_mean_W * T;
  s["hinge_power_mean_W"] = spring.mean_W;

  if (!disturbed) {
    res.series = std::move(cycle);
  } else {
    // ---- the impulse (seed 000 eqs. 12-15), from the periodic state on ----
    const Real mw = cfg.insect.wing.mass_kg();
    const Real t_start = hinge.time_s(); // start of disturbed cycle 1
    ImpulseDisturbance imp;
    imp.force_N = dcfg.magnitude_wing_weights * mw * kGravity_m_s2 * dcfg.direction;
    // on from the step nearest the requested start (times are t0 + n dt: the half step keeps
    // the step at the start itself from being lost to rounding)
    const Real t_onset = t_start + ((dcfg.start_cycle - 1) + dcfg.start_phase_cycle) * T;
    imp.start_s = t_onset - 0.5 * dt;
    imp.duration_s = dcfg.duration_cycle * T;
    hinge.set_disturbance(imp);
    const std::size_t n = rows * static_cast<std::size_t>(dcfg.cycles);
    TimeSeries dts;
    const std::size_t dfirst = add_standard_columns(dts, n);
    const HingeColumns dcols(dts, n);
    const std::size_t c_beats = add_column(dts, "wingbeats", "-", n),
                      c_fref = add_column(dts, "force_z_reference_N", "N", n),
                      c_cz = add_column(dts, "cz_e", "-", n),
                      c_eref = add_column(dts, "eta_reference_deg", "deg", n),
                      c_fp = add_column(dts, "disturbance_force_N", "N", n);
    const std::vector<Real> &fz_ref = cycle.column("force_z_N");
    Real angular_impulse = 0; // |eq. 15| about the body centre of mass, right wing [N m s]
    Vec3 ang = Vec3::Zero();
    for (std::size_t k = 0; k < n; ++k) {
      if (cancelled())
        return fail(RunStatus::kCancelled,
                    "cancelled in disturbed cycle " + std::to_string(k / rows + 1));
      record_step(dts, dfirst, dcols, k, hinge, R);
      const Real t = hinge.time_s();
      dts.columns[c_beats][k] = (t - t_start) / T;
      dts.columns[c_fref][k] = fz_ref[k % rows];
      dts.columns[c_eref][k] = eta[k % rows];
      dts.columns[c_fp][k] = imp.active(t) ? imp.force_N.norm() : 0.0;
      if (imp.active(t)) {
        const WingState &ws = hinge.state(Side::kRight);
        Mat3 E;
        E.col(0) = ws.e_c;
        E.col(1) = ws.e_s;
        E.col(2) = ws.e_n;
        const Vec3 r = ws.hinge_pos - ws.body_pos + E * cfg.insect.wing.centre_of_mass_local_m();
        ang += r.cross(imp.force_N) * dt; // seed 000 eq. 15, rectangle rule
      }
      if (!hinge.step())
        return fail(RunStatus::kFailed, hinge.failure());
      if (control.progress && k % rows == 0)
        control.progress(0.5 + 0.5 * static_cast<double>(k) / static_cast<double>(n),
                         "disturbed cycle " + std::to_string(k / rows + 1) + " of " +
                             std::to_string(dcfg.cycles));
    }
    angular_impulse = ang.norm();
    const Real fz_mean = s["vertical_force_mean_N"].get<Real>();
    if (!(std::abs(fz_mean) > 0))
      return fail(RunStatus::kFailed, "the undisturbed mean vertical force is zero: C_z,e "
                                      "(seed 000 eq. 16) is not defined");
    // the windows of the last rows reach half a period past the record: simulate on (no
    // rows recorded) so that every row has its full window
    std::vector<Real> fz_all = dts.column("force_z_N");
    fz_all.reserve(n + rows);
    const std::size_t needed = n + rows - rows / 2;
    while (fz_all.size() < needed) { // the state at t_start + n dt on
      fz_all.push_back(hinge.loads(Side::kRight).f_aero.z() + hinge.loads(Side::kLeft).f_aero.z());
      if (fz_all.size() < needed && !hinge.step())
        return fail(RunStatus::kFailed, hinge.failure());
    }
    const std::vector<Real> cz = normalised_vertical_force(fz_all, fz_ref, steps, fz_mean);
    Real cz_min = 1e300, cz_max = -1e300;
    long long last_out = -1; // the last row outside the band
    for (std::size_t k = 0; k < n; ++k) {
      dts.columns[c_cz][k] = cz[k];
      cz_min = std::min(cz_min, cz[k]);
      cz_max = std::max(cz_max, cz[k]);
      if (!(std::abs(cz[k] - 1) <= dcfg.recovery_tolerance))
        last_out = static_cast<long long>(k);
    }
    const Real t_imp = t_onset - t_start;
    const bool recovered = last_out < static_cast<long long>(n) - 1;
    // recovered from the first row back inside the band on
    const Real t_last = last_out < 0 ? t_imp : static_cast<Real>(last_out + 1) * dt;
    Real eta_dev = 0;
    const std::vector<Real> &deta = dts.column("eta_deg");
    for (std::size_t k = 0; k < n; ++k)
      eta_dev = std::max(eta_dev, std::abs(deta[k] - eta[k % rows]));
    s["disturbance_force_per_wing_N"] = imp.force_N.norm();
    s["disturbance_force_x_N"] = imp.force_N.x();
    s["disturbance_force_z_N"] = imp.force_N.z();
    s["disturbance_start_wingbeats"] = t_imp / T;
    s["disturbance_duration_s"] = imp.duration_s;
    s["disturbance_impulse_per_wing_N_s"] = imp.force_N.norm() * imp.duration_s;
    s["disturbance_angular_impulse_N_m_s"] = angular_impulse;
    s["disturbance_cz_min"] = cz_min;
    s["disturbance_cz_max"] = cz_max;
    s["disturbance_recovered"] = recovered ? 1 : 0;
    s["disturbance_recovery_wingbeats"] = std::max(0.0, (t_last - t_imp) / T);
    s["disturbance_recovery_tolerance"] = dcfg.recovery_tolerance;
    s["disturbance_eta_deviation_max_deg"] = eta_dev;
    s["disturbance_cycles"] = dcfg.cycles;
    res.series = std::move(dts);
    res.series_note = "the disturbed cycles after the hinge motion became periodic (wingbeats "
                      "counts from their start); force_z_reference_N and eta_reference_deg "
                      "repeat the undisturbed periodic cycle; cz_e is seed 000 eq. 16, each row's "
                      "window complete (the motion was simulated half a period past the last row)";
  }
  res.element_evaluations =
      hinge.aero_evaluations() * static_cast<long long>(cfg.insect.wing.blades.size());
  return finish_run(res, std::move(s), t0, control);
}

} // namespace wb
