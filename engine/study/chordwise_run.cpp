#include "study/chordwise_run.hpp"

#include "energetics/power.hpp"
#include "study/cycle_series.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace wb {

RunResult run_chordwise(const RunConfig &cfg, const RunControl &control) {
  const auto t0 = std::chrono::steady_clock::now();
  RunResult res;
  auto fail = [&](RunStatus st, const std::string &why) {
    res.status = st;
    res.error = why;
    return res;
  };
  const ChordwiseConfig &cc = cfg.chordwise;
  ChordwiseOptions opt = cc.options;
  opt.steps_per_cycle = cfg.sim.steps_per_cycle;
  auto make = [&](const ChordwiseOptions &o) {
    return std::make_unique<ChordwiseBladeElement>(cfg.insect.wing, cfg.aero, cfg.angles, cfg.body,
                                                   cfg.insect.body.hinge_right_m, cfg.frequency_hz,
                                                   o);
  };
  std::unique_ptr<ChordwiseBladeElement> cw;
  try {
    cw = make(opt);
    if (cc.frequency_ratio > 0) {
      // f1 grows as sqrt(E): the modulus that gives the requested f / f1
      const Real r = cw->scales().frequency_ratio;
      opt.youngs_modulus_Pa *= (r / cc.frequency_ratio) * (r / cc.frequency_ratio);
      cw = make(opt);
    }
  } catch (const SimError &e) {
    return fail(RunStatus::kFailed, std::string("chordwise beam: ") + e.what());
  }

  const int steps = cfg.sim.steps_per_cycle;
  const std::size_t rows = static_cast<std::size_t>(steps);
  const Real R = cfg.insect.wing.length_m;
  TimeSeries &ts = res.series;
  const std::size_t first = add_standard_columns(ts, rows);
  const std::size_t c_rigid = add_column(ts, "eta_rigid_deg", "deg", rows),
                    c_pp = add_column(ts, "passive_pitch_deg", "deg", rows),
                    c_ppl = add_column(ts, "left_passive_pitch_deg", "deg", rows),
                    c_te = add_column(ts, "te_deflection_over_chord", "-", rows);
  PeriodicityCheck periodicity(1, rows); // the right wing's passive pitch
  Real change = std::numeric_limits<Real>::infinity();
  int cycles = 0;
  bool periodic = false;
  while (cycles < cc.max_cycles) {
    for (std::size_t k = 0; k < rows; ++k) {
      if (control.stop && control.stop->load(std::memory_order_relaxed))
        return fail(RunStatus::kCancelled,
                    "cancelled in cycle " + std::to_string(cycles + 1) + " of the chordwise run");
      if (!cw->step())
        return fail(RunStatus::kFailed, "chordwise coupling: " + cw->failure());
      // rows k = 0..steps-1 hold t = (cycle + (k + 1) / steps) T: row steps-1 is the cycle's
      // end, which is the start of the next one (periodic)
      const std::size_t row = (k + 1) % rows;
      const WingState ws[2] = {cw->state(Side::kRight), cw->state(Side::kLeft)};
      const WingLoads ld[2] = {cw->loads(Side::kRight), cw->loads(Side::kLeft)};
      record_standard_row(ts, first, row, ws, ld, R);
      const ChordwiseStep &o = cw->current();
      ts.columns[c_rigid][row] = cfg.angles.eta->eval(o.t_s).v * kRadToDeg;
      ts.columns[c_pp][row] = o.passive_pitch_rad[0] * kRadToDeg;
      ts.columns[c_ppl][row] = o.passive_pitch_rad[1] * kRadToDeg;
      ts.columns[c_te][row] = o.te_deflection_over_chord[0];
      periodicity.record(0, row, o.passive_pitch_rad[0]);
      if (std::abs(o.te_deflection_over_chord[0]) > 1.0)
        return fail(RunStatus::kFailed,
                    "the chord bent by more than its length (v_TE / c = " +
                        std::to_string(o.te_deflection_over_chord[0]) +
                        " at t = " + std::to_string(o.t_s) +
                        " s): outside the linear beam's range; stiffen the wing (a larger "
                        "youngs_modulus_Pa or thickness_over_chord, a smaller frequency_ratio)");
    }
    change = periodicity.end_cycle();
    cycles = periodicity.cycles();
    if (control.progress)
      control.progress(
          std::min(0.99, static_cast<double>(cycles) / std::max(cc.min_cycles, 10)),
          "chordwise cycle " + std::to_string(cycles) +
              (cycles > 1 ? ", passive pitch change " + std::to_string(change * kRadToDeg) + " deg"
                          : std::string()));
    if (cycles >= cc.min_cycles && change < cc.periodic_tolerance_rad) {
      periodic = true;
      break;
    }
  }
  if (!periodic)
    return fail(RunStatus::kFailed,
                "the passive pitch is not periodic after " + std::to_string(cycles) +
                    " cycles (last change " + std::to_string(change * kRadToDeg) +
                    " deg): raise /chordwise/max_cycles or add damping (rayleigh_mass)");
  // the rows start at t = cycle start: shift times so that row 0 is t = 0 of the cycle
  const Real T = 1.0 / cfg.frequency_hz;
  std::vector<Real> &t = ts.columns[first]; // t_s is the first standard column
  for (std::size_t i = 0; i < rows; ++i)
    t[i] = static_cast<Real>(i) * T / steps;

  Json s = standard_summary(cfg, ts, first, stroke_amplitude_rad(cfg));
  const ChordwiseScales &sc = cw->scales();
  const std::vector<Real> &pp = ts.columns[c_pp], &te = ts.columns[c_te];
  s["cycles"] = cycles;
  s["chordwise_cycles_to_periodic"] = cycles;
  s["chordwise_periodic_change_deg"] = change * kRadToDeg;
  s["chordwise_passive_pitch_amplitude_deg"] =
      0.5 * (*std::max_element(pp.begin(), pp.end()) - *std::min_element(pp.begin(), pp.end()));
  s["chordwise_passive_pitch_mean_deg"] = mean_of(pp);
  Real te_max = 0;
  for (Real v : te)
    te_max = std::max(te_max, std::abs(v));
  s["chordwise_te_deflection_max_over_chord"] = te_max;
  s["chordwise_youngs_modulus_Pa"] = opt.youngs_modulus_Pa;
  s["chordwise_frequency_ratio"] = sc.frequency_ratio;
  s["chordwise_first_frequency_hz"] = sc.first_frequency_hz;
  s["chordwise_pi0"] = sc.pi0;
  s["chordwise_pi1"] = sc.pi1;
  s["chordwise_reduced_frequency"] = sc.reduced_frequency;
  s["chordwise_reference_velocity_m_s"] = sc.reference_velocity_m_s;
  s["chordwise_section_r_m"] = sc.r_m;
  s["chordwise_section_chord_m"] = sc.chord_m;
  res.element_evaluations =
      2LL * steps * cycles * static_cast<long long>(cfg.insect.wing.blades.size());
  return finish_run(res, std::move(s), t0, control);
}

} // namespace wb
