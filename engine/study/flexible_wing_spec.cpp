// /flexible_wing of a run spec (schemas/run_spec.schema.json; docs/API.md "Flexible wing CFD
// runs"): seed 001's morphology, the wing's structure, the initial flapping controls, the flow
// grid, the coupling and the analysis options, into FlexibleWingSetup, FlapControls and
// CfdHoverOptions (defaults: theirs, seed 001 §2.3). Ranges and the domain's size against the
// stroke are checked here with the spec's pointers; the rest of what FlexibleWingFlow checks
// (the mask's thickness, the beam) is asked of a probe on the coarsest grid and the smallest
// domain that holds the stroke (a few thousand cells: a validation stays a few milliseconds,
// also for the members of a sweep), its pointers ("/flexible_wing/cells_per_chord") mapped to
// the spec's (/flexible_wing/grid/cells_per_chord).
#include "core/text.hpp"
#include "study/flexible_wing_run.hpp"
#include "study/spec_reader.hpp"

#include <algorithm>
#include <cmath>

namespace wb {

namespace {

std::string fmt(double x) { return number_text(x); }

// the coarsest grid FlexibleWingFlow takes: the probe that checks a setup is built on it
// (its checks do not depend on the resolution but the grid's size limit, checked here)
constexpr int kProbeCellsPerChord = 8;
// the probe's domain: this much beyond the smallest that holds the stroke [chords]
constexpr Real kProbeMarginChords = 2;
// FlexibleWingFlow's limit on the grid (cells_x x cells_y)
constexpr double kMaxFlexibleWingCells = 6.7e7;

// a number in (lo, hi] (open_lo) or [lo, hi], its default when absent
Real number_in(Reader &rd, const std::string &ptr, Real def, Real lo, Real hi, bool open_lo,
               const std::string &unit = "") {
  const Real v = rd.num_or(ptr, def);
  const bool ok = (open_lo ? v > lo : v >= lo) && v <= hi;
  if (!ok)
    rd.fail(ptr, "must lie in " + std::string(open_lo ? "(" : "[") + fmt(lo) + ", " + fmt(hi) +
                     "]" + (unit.empty() ? "" : " " + unit));
  return v;
}

// an integer in [lo, hi] (read as a double and range-checked before the cast)
int integer_in(Reader &rd, const std::string &ptr, int def, int lo, int hi) {
  if (!rd.has(ptr))
    return def;
  const double v = rd.num(ptr);
  if (!(v >= lo && v <= hi) || v != std::floor(v)) {
    rd.fail(ptr, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return def;
  }
  return static_cast<int>(v);
}

} // namespace

void read_flexible_wing(Reader &rd, RunConfig &cfg) {
  const std::string w = "/flexible_wing";
  FlexibleWingConfig &fc = cfg.flexible_wing;
  fc.enabled = true;
  // a run of its own kind: the insect, its kinematics and the blade-element options do not
  // apply, and a /cfd run is another kind
  for (const char *other : {"/insect", "/kinematics", "/aero", "/simulation", "/hinge",
                            "/disturbance", "/bending", "/chordwise", "/flight", "/control"})
    if (rd.has(other))
      rd.fail(other, std::string("a /flexible_wing run takes its wing, body and flapping from "
                                 "/flexible_wing; ") +
                         other +
                         " belongs to the blade-element runs (leave it out, or start from a "
                         "flexible-wing preset)");

  FlexibleWingSetup &S = fc.setup;
  // morphology, body and air (seed 001 §2.3)
  const std::string m = w + "/morphology";
  S.frequency_hz = number_in(rd, m + "/frequency_hz", S.frequency_hz, 0, 1e4, true, "Hz");
  S.chord_m = number_in(rd, m + "/chord_m", S.chord_m, 0, 1, true, "m");
  S.wing_length_m = number_in(rd, m + "/wing_length_m", S.wing_length_m, 0, 10, true, "m");
  S.r2_m = number_in(rd, m + "/r2_m", S.r2_m, 0, 10, true, "m");
  if (S.r2_m > S.wing_length_m)
    rd.fail(m + "/r2_m", "the radius of the second moment of area (" + fmt(S.r2_m) +
                             " m) lies beyond the wing's length (" + fmt(S.wing_length_m) + " m)");
  S.wings = integer_in(rd, m + "/wings", S.wings, 1, 2);
  S.K = rd.num_or(m + "/K", S.K);
  if (!(S.K > 0 && S.K < 1))
    rd.fail(m + "/K", "must lie in (0, 1) (seed 001 eq. 2.1; 0.01 is nearly a sinusoid)");
  S.hinge_forward_m = number_in(rd, m + "/hinge_forward_m", S.hinge_forward_m, -1, 1, false, "m");
  S.hinge_above_m = number_in(rd, m + "/hinge_above_m", S.hinge_above_m, -1, 1, false, "m");
  S.air_density_kg_m3 =
      number_in(rd, m + "/air_density_kg_m3", S.air_density_kg_m3, 0, 1e4, true, "kg/m^3");
  S.air_viscosity_m2_s =
      number_in(rd, m + "/air_viscosity_m2_s", S.air_viscosity_m2_s, 0, 1e3, true, "m^2/s");
  S.mass_kg = number_in(rd, m + "/mass_kg", S.mass_kg, 0, 1000, true, "kg");
  S.Iyy_kg_m2 = number_in(rd, m + "/pitch_inertia_kg_m2", S.Iyy_kg_m2, 0, 1000, true, "kg m^2");
  S.gravity_m_s2 = number_in(rd, m + "/gravity_m_s2", S.gravity_m_s2, 0, 100, false, "m/s^2");

  // the wing's structure: a flexible beam (f / f1 or E) or a rigid chord with a pitch schedule
  const std::string st = w + "/structure";
  S.flexible = rd.bool_or(st + "/flexible", true);
  // analyse_cfd_hover flies the flexible wing first and then, for the comparison, a rigid wing
  // on the flexible wing's own hover pitch; a rigid wing alone on a given schedule it does
  // not run (FlexibleWingFlow does: the schedule is checked below all the same)
  if (!S.flexible)
    rd.fail(st + "/flexible", "the analysis (flight/cfd_hover.hpp) runs the flexible wing and "
                              "then a rigid wing on the flexible wing's hover pitch "
                              "(analysis.rigid_comparison); a rigid wing alone on "
                              "pitch_schedule_deg is not available yet");
  const bool has_ratio = rd.has(st + "/frequency_ratio"),
             has_modulus = rd.has(st + "/youngs_modulus_Pa");
  if (has_ratio && has_modulus)
    rd.fail(st + "/frequency_ratio",
            "give the frequency ratio f/f1 or Young's modulus youngs_modulus_Pa, not both");
  if (has_modulus) {
    S.youngs_modulus_Pa =
        number_in(rd, st + "/youngs_modulus_Pa", S.youngs_modulus_Pa, 0, 1e13, true, "Pa");
  } else {
    S.youngs_modulus_Pa = 0; // f / f1 sets it
    S.frequency_ratio = number_in(rd, st + "/frequency_ratio", S.frequency_ratio, 0, 10, true);
  }
  S.thickness_over_chord =
      number_in(rd, st + "/thickness_over_chord", S.thickness_over_chord, 0, 0.5, true);
  S.wing_density_kg_m3 =
      number_in(rd, st + "/wing_density_kg_m3", S.wing_density_kg_m3, 0, 1e5, true, "kg/m^3");
  S.elements = integer_in(rd, st + "/elements", S.elements, 2, 128);
  S.spectral_radius = number_in(rd, st + "/spectral_radius", S.spectral_radius, 0, 1, false);
  const std::string ps = w + "/pitch_schedule_deg";
  if (rd.has(ps)) {
    if (S.flexible)
      rd.fail(ps, "a pitch schedule is the rigid wing's (structure.flexible false); the flexible "
                  "wing's pitch is passive");
    const std::vector<Real> p = rd.nums(ps);
    if (p.size() < 3 || p.size() > 1000)
      rd.fail(ps, "needs 3 to 1000 samples (uniform phases k / n of one cycle), has " +
                      std::to_string(p.size()));
    S.pitch_schedule_rad.clear();
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (!(std::abs(p[k]) <= 90))
        rd.fail(ps + "/" + std::to_string(k), "must lie in [-90, 90] deg");
      S.pitch_schedule_rad.push_back(deg(p[k]));
    }
  } else if (!S.flexible) {
    rd.fail(ps, "a rigid wing (structure.flexible false) needs its pitch schedule: the pitch "
                "from the chord normal to the stroke plane at uniform phases of one cycle [deg]");
  }

  // the initial flapping controls (seed 001 §2.1); the trim starts here
  const std::string c = w + "/controls";
  fc.controls.amplitude_rad = deg(number_in(
      rd, c + "/amplitude_deg", fc.controls.amplitude_rad * kRadToDeg, 0, 90, true, "deg"));
  fc.controls.stroke_plane_rad =
      deg(number_in(rd, c + "/stroke_plane_deg", fc.controls.stroke_plane_rad * kRadToDeg, -90, 90,
                    false, "deg"));
  fc.controls.offset_rad = deg(
      number_in(rd, c + "/offset_deg", fc.controls.offset_rad * kRadToDeg, -90, 90, false, "deg"));

  // the flow grid
  const std::string g = w + "/grid";
  S.cells_per_chord = integer_in(rd, g + "/cells_per_chord", S.cells_per_chord, 8, 256);
  S.domain_width_chords =
      number_in(rd, g + "/domain_width_chords", S.domain_width_chords, 0, 200, true, "chords");
  S.domain_height_chords =
      number_in(rd, g + "/domain_height_chords", S.domain_height_chords, 0, 200, true, "chords");
  S.hinge_height_fraction = rd.num_or(g + "/hinge_height_fraction", S.hinge_height_fraction);
  if (!(S.hinge_height_fraction > 0.2 && S.hinge_height_fraction < 0.9))
    rd.fail(g + "/hinge_height_fraction", "must lie in (0.2, 0.9) (of the domain's height)");
  S.sponge_chords = number_in(rd, g + "/sponge_chords", S.sponge_chords, 0.5, 10, false, "chords");
  // absent: the solver's default 0.1 w / U (every recorded seed 001 result)
  if (rd.has(g + "/sponge_time_s"))
    S.sponge_time_s = number_in(rd, g + "/sponge_time_s", 0, 0, 1, true, "s");
  S.mask_thickness_cells =
      number_in(rd, g + "/mask_thickness_cells", S.mask_thickness_cells, 4, 16, false, "cells");
  S.cfl = number_in(rd, g + "/cfl", S.cfl, 0, 1, true);
  S.threads = integer_in(rd, g + "/threads", S.threads, 1, 64);

  // the strong coupling of flow and beam
  const std::string k = w + "/coupling";
  S.tolerance = number_in(rd, k + "/tolerance_chords", S.tolerance, 0, 0.1, true, "chords");
  S.max_subiterations = integer_in(rd, k + "/max_subiterations", S.max_subiterations, 1, 1000);
  S.initial_relaxation = number_in(rd, k + "/initial_relaxation", S.initial_relaxation, 0, 1, true);

  // the analysis (flight/cfd_hover.hpp)
  const std::string a = w + "/analysis";
  CfdHoverOptions &o = fc.options;
  o.startup_cycles = integer_in(rd, a + "/startup_cycles", o.startup_cycles, 1, 1000);
  o.settle_cycles = integer_in(rd, a + "/settle_cycles", o.settle_cycles, 0, 100);
  o.average_cycles = integer_in(rd, a + "/average_cycles", o.average_cycles, 1, 100);
  o.trim = rd.bool_or(a + "/trim", o.trim);
  o.trim_tolerance = number_in(rd, a + "/trim_tolerance", o.trim_tolerance, 0, 1, true);
  o.max_trim_iterations = integer_in(rd, a + "/max_trim_iterations", o.max_trim_iterations, 1, 100);
  o.jacobian_step_rad = deg(
      number_in(rd, a + "/jacobian_step_deg", o.jacobian_step_rad * kRadToDeg, 0, 10, true, "deg"));
  o.max_step_rad =
      deg(number_in(rd, a + "/max_step_deg", o.max_step_rad * kRadToDeg, 0, 45, true, "deg"));
  o.derivatives = rd.bool_or(a + "/derivatives", o.derivatives);
  o.velocity_fraction = number_in(rd, a + "/velocity_fraction", o.velocity_fraction, 0, 0.5, true);
  o.rate_fraction = number_in(rd, a + "/rate_fraction", o.rate_fraction, 0, 0.5, true);
  o.derivative_settle_cycles =
      integer_in(rd, a + "/derivative_settle_cycles", o.derivative_settle_cycles, 0, 100);
  o.derivative_average_cycles =
      integer_in(rd, a + "/derivative_average_cycles", o.derivative_average_cycles, 1, 100);
  o.derivative_starts = integer_in(rd, a + "/derivative_starts", o.derivative_starts, 1, 16);
  o.rigid_comparison = rd.bool_or(a + "/rigid_comparison", S.flexible && o.rigid_comparison);
  if (o.rigid_comparison && !S.flexible)
    rd.fail(a + "/rigid_comparison", "the rigid comparison flies the flexible wing's hover "
                                     "pitch schedule: it needs structure.flexible true");
  o.trim_rigid = rd.bool_or(a + "/trim_rigid", o.trim_rigid);
  o.free_flight_cycles = integer_in(rd, a + "/free_flight_cycles", o.free_flight_cycles, 0, 1000);
  o.chord_snapshots = integer_in(rd, a + "/chord_snapshots", o.chord_snapshots, 1, 64);

  if (!rd.problems.empty())
    return;
  // the domain holds the stroke with both sponges and 3 chords across, both sponges and 4
  // chords in height (FlexibleWingFlow's rule)
  const Real stroke_chords = 2 * S.r2_m * fc.controls.amplitude_rad / S.chord_m;
  const Real min_width = stroke_chords + 2 * S.sponge_chords + 3,
             min_height = 2 * S.sponge_chords + 4;
  if (S.domain_width_chords < min_width)
    rd.fail(g + "/domain_width_chords",
            "must be at least " + fmt(min_width) +
                " chords: the stroke 2 r2 Z / c = " + fmt(stroke_chords) +
                " chords, two sponges of " + fmt(S.sponge_chords) + " chords and 3 chords");
  if (S.domain_height_chords < min_height)
    rd.fail(g + "/domain_height_chords", "must be at least " + fmt(min_height) +
                                             " chords: two sponges of " + fmt(S.sponge_chords) +
                                             " chords and 4 chords");
  // the grid's size (the probe below is coarser)
  const FlexibleWingEstimate e = estimate_flexible_wing(fc);
  if (static_cast<double>(e.cells_x) * e.cells_y > kMaxFlexibleWingCells)
    rd.fail(g + "/cells_per_chord", "the grid of " + std::to_string(e.cells_x) + " x " +
                                        std::to_string(e.cells_y) + " cells exceeds " +
                                        fmt(kMaxFlexibleWingCells) + " cells");
  if (!rd.problems.empty())
    return;
  // FlexibleWingFlow's checks of the whole setup, on the coarsest grid and a small domain
  FlexibleWingSetup probe = S;
  probe.cells_per_chord = kProbeCellsPerChord;
  probe.threads = 1;
  probe.domain_width_chords = std::min(S.domain_width_chords, min_width + kProbeMarginChords);
  probe.domain_height_chords = std::min(S.domain_height_chords, min_height + kProbeMarginChords);
  try {
    const FlexibleWingFlow flow(probe, fc.controls);
  } catch (const SimError &err) {
    for (const Problem &p : err.problems())
      rd.fail(flexible_wing_spec_pointer(p.pointer), p.message);
  }
}

} // namespace wb
