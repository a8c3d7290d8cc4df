// /cfd of a run spec (schemas/run_spec.schema.json; docs/API.md "CFD runs"): the domain, the
// fluid, the bodies with their shapes and prescribed motions, checked for what the solver
// cannot resolve (a body in the sponge layer or outside the domain, too few cells across a
// body) with the spec's pointers. What each member means is in the schema's descriptions.
#include "cfd/flow_run.hpp"
#include "core/text.hpp"
#include "study/cfd_run.hpp"
#include "study/spec_reader.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace wb {

namespace {

// cells across the thinnest part of a body, and along its largest size, below which the mask
// cannot represent it: the mask's band reaches 1.4 cells inside the surface (offset 0.4), so
// a body thinner than 2.8 cells never reaches chi = 1 and is partly porous; 4 keep a solid
// core of a cell (FlowSolver::min_solid_thickness(), docs/CFD.md "Mask")
constexpr Real kMinCellsAcrossThickness = 4;
constexpr Real kMinCellsAlongSize = 8;
constexpr int kMinCellsPerDirection = 16;
constexpr int kMaxCellsPerDirection = 16384;
constexpr double kMaxCells = 67108864.0; // 2^26 cells (8192 x 8192)
constexpr std::size_t kMaxOutputs = 200;
constexpr double kMaxRows = 1e5; // time-series rows (duration / sample interval)
constexpr std::size_t kMaxBodies = 8;

std::string fmt(double x) { return number_text(x); }

Real positive(Reader &rd, const std::string &ptr, Real def, Real hi = 1e12) {
  const Real v = rd.num_or(ptr, def);
  if (!(v > 0 && v <= hi))
    rd.fail(ptr, "must be positive (at most " + fmt(hi) + ")");
  return v;
}

// [a, b] of two finite numbers; ordered: b > a
bool pair_of(Reader &rd, const std::string &ptr, Real &a, Real &b, bool ordered) {
  const Json *v = rd.get(ptr);
  if (!v)
    return false;
  const std::vector<Real> x = rd.nums(ptr);
  if (x.size() != 2) {
    rd.fail(ptr, "must have 2 numbers");
    return false;
  }
  if (!std::isfinite(x[0]) || !std::isfinite(x[1])) {
    rd.fail(ptr, "must be finite");
    return false;
  }
  a = x[0];
  b = x[1];
  if (ordered && !(b > a)) {
    rd.fail(ptr, "the upper bound " + fmt(b) + " m must be above the lower " + fmt(a) + " m");
    return false;
  }
  return true;
}

// smallest thickness and largest size of a shape [m], and the members that set them
struct ShapeSizes {
  Real thickness = 0, size = 0;
  std::string thickness_key, size_key;
};

cfd::Shape2 read_shape(Reader &rd, const std::string &p, ShapeSizes &sz) {
  cfd::Shape2 s;
  const std::string type = rd.str_or(p + "/type", "");
  if (type == "circle") {
    const Real d = positive(rd, p + "/diameter_m", 1);
    s.kind = cfd::Shape2::Kind::kCircle;
    s.a = s.b = 0.5 * d;
    sz = {d, d, "diameter_m", "diameter_m"};
  } else if (type == "ellipse") {
    const Real c = positive(rd, p + "/chord_m", 1), t = positive(rd, p + "/thickness_m", 1);
    s.kind = cfd::Shape2::Kind::kEllipse;
    s.a = 0.5 * c;
    s.b = 0.5 * t;
    sz = {std::min(c, t), std::max(c, t), c < t ? "chord_m" : "thickness_m",
          c < t ? "thickness_m" : "chord_m"};
  } else if (type == "plate" || type == "naca") {
    const Real c = positive(rd, p + "/chord_m", 1);
    const Real pivot = rd.num_or(p + "/pivot_over_chord", 0.25);
    if (!(pivot >= 0 && pivot <= 1))
      rd.fail(p + "/pivot_over_chord", "must lie in [0, 1] (0: leading edge, 1: trailing edge)");
    s.a = c;
    s.pivot = pivot * c;
    if (type == "plate") {
      const Real t = positive(rd, p + "/thickness_m", 0.1 * c);
      if (t > c)
        rd.fail(p + "/thickness_m", "a plate thicker than its chord (" + fmt(c) + " m)");
      s.kind = cfd::Shape2::Kind::kPlate;
      s.b = t;
      sz = {t, c, "thickness_m", "chord_m"};
    } else {
      const Real r = rd.num_or(p + "/thickness_ratio", 0.12);
      if (!(r > 0 && r <= 0.4))
        rd.fail(p + "/thickness_ratio", "must lie in (0, 0.4] (NACA 00xx: xx / 100)");
      s.kind = cfd::Shape2::Kind::kNaca;
      s.b = r;
      sz = {r * c, c, "thickness_ratio", "chord_m"};
    }
  } else {
    rd.fail(p + "/type", "must be one of circle, ellipse, plate, naca");
  }
  return s;
}

CfdMotion read_motion(Reader &rd, const std::string &p) {
  CfdMotion m;
  if (!rd.has(p))
    return m;
  const std::string type = rd.str_or(p + "/type", "");
  if (type == "fixed") {
    m.type = CfdMotion::Type::kFixed;
  } else if (type == "oscillation") {
    m.type = CfdMotion::Type::kOscillation;
    m.frequency_hz = positive(rd, p + "/frequency_hz", 1, 1e6);
    m.heave_amplitude_m = rd.num_or(p + "/heave_amplitude_m", 0);
    if (!(m.heave_amplitude_m >= 0))
      rd.fail(p + "/heave_amplitude_m", "must not be negative");
    Real dx = 0, dy = 1;
    if (pair_of(rd, p + "/heave_direction", dx, dy, false)) {
      const Real n = std::hypot(dx, dy);
      if (!(n > 0))
        rd.fail(p + "/heave_direction", "must not be the zero vector");
      else
        m.heave_direction = Eigen::Vector2d(dx / n, dy / n);
    }
    m.pitch_amplitude_rad = deg(rd.num_or(p + "/pitch_amplitude_deg", 0));
    if (!(std::abs(m.pitch_amplitude_rad) <= kPi))
      rd.fail(p + "/pitch_amplitude_deg", "must lie in [-180, 180] deg");
    m.phase_rad = deg(rd.num_or(p + "/phase_deg", 0));
    m.pitch_phase_rad = deg(rd.num_or(p + "/pitch_phase_deg", 90));
    if (m.heave_amplitude_m == 0 && m.pitch_amplitude_rad == 0)
      rd.fail(p, "an oscillation needs a heave or a pitch amplitude (type fixed for none)");
  } else if (type == "rotation_pulse") {
    m.type = CfdMotion::Type::kRotationPulse;
    m.rate_rad_s = rd.num(p + "/rate_rad_s");
    if (!(std::abs(m.rate_rad_s) <= 1e6))
      rd.fail(p + "/rate_rad_s", "must be a rotation rate of at most 1e6 rad/s in magnitude");
    m.start_s = rd.num_or(p + "/start_s", 0);
    m.end_s = rd.num(p + "/end_s");
    if (!(m.start_s >= 0))
      rd.fail(p + "/start_s", "must not be negative");
    if (!(m.end_s > m.start_s))
      rd.fail(p + "/end_s", "must be after start_s (" + fmt(m.start_s) + " s)");
  } else {
    rd.fail(p + "/type", "must be one of fixed, oscillation, rotation_pulse");
  }
  return m;
}

bool valid_name(const std::string &n) {
  if (n.empty() || n.size() > 31 || !(n[0] >= 'a' && n[0] <= 'z'))
    return false;
  return std::all_of(n.begin(), n.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

} // namespace

void read_cfd(Reader &rd, RunConfig &cfg) {
  const std::string c = "/cfd";
  CfdConfig &cc = cfg.cfd;
  cc.enabled = true;
  // a CFD run is its own kind: the wing, its kinematics and the blade-element options do not
  // apply (the flexible wing of seed 001 in its flow is the /flexible_wing run kind)
  for (const char *other : {"/insect", "/kinematics", "/aero", "/simulation", "/hinge",
                            "/disturbance", "/bending", "/chordwise", "/flight", "/control"})
    if (rd.has(other))
      rd.fail(other, std::string("a /cfd run takes its bodies from /cfd/bodies; ") + other +
                         " belongs to the blade-element runs (leave it out, or start from a CFD "
                         "preset)");
  if (rd.has("/flexible_wing"))
    rd.fail("/flexible_wing", "a /cfd run and a /flexible_wing run are two kinds: give one of "
                              "them");

  // bodies first: the reference length defaults to the first body's size
  std::vector<ShapeSizes> sizes;
  const Json *bodies = rd.get(c + "/bodies");
  if (!bodies || !bodies->is_array() || bodies->empty()) {
    rd.fail(c + "/bodies", "a CFD run needs at least one body");
  } else if (bodies->size() > kMaxBodies) {
    rd.fail(c + "/bodies", "at most " + std::to_string(kMaxBodies) + " bodies");
  } else {
    std::set<std::string> names;
    for (std::size_t i = 0; i < bodies->size(); ++i) {
      const std::string b = c + "/bodies/" + std::to_string(i);
      CfdBodyConfig body;
      body.name = rd.str_or(b + "/name", "body_" + std::to_string(i + 1));
      if (!valid_name(body.name))
        rd.fail(b + "/name", "must be 1 to 31 lower-case letters, digits and _, starting with a "
                             "letter (it prefixes summary keys)");
      else if (!names.insert(body.name).second)
        rd.fail(b + "/name", "names body '" + body.name + "' twice");
      ShapeSizes sz;
      if (!rd.has(b + "/shape"))
        rd.fail(b + "/shape", "required: the body's shape");
      else
        body.shape = read_shape(rd, b + "/shape", sz);
      Real x = 0, y = 0;
      if (pair_of(rd, b + "/position_m", x, y, false))
        body.position_m = Eigen::Vector2d(x, y);
      body.angle_rad = deg(rd.num_or(b + "/angle_deg", 0));
      body.motion = read_motion(rd, b + "/motion");
      const Real extent = sz.size > 0 ? cfd::shape_extent(body.shape) : 0;
      const CfdMotion &m = body.motion;
      const Real omega = 2 * kPi * m.frequency_hz;
      switch (m.type) {
      case CfdMotion::Type::kFixed:
        body.reach_m = extent;
        break;
      case CfdMotion::Type::kOscillation:
        body.reach_m = extent + m.heave_amplitude_m;
        body.max_speed_m_s =
            omega * (m.heave_amplitude_m + std::abs(m.pitch_amplitude_rad) * extent);
        break;
      case CfdMotion::Type::kRotationPulse:
        body.reach_m = extent;
        body.max_speed_m_s = std::abs(m.rate_rad_s) * extent;
        break;
      }
      cc.bodies.push_back(body);
      sizes.push_back(sz);
    }
  }

  // fluid and reference values
  const Real first_size = sizes.empty() ? 1 : std::max<Real>(sizes.front().size, 0);
  cc.reference_length_m = positive(rd, c + "/reference_length_m", first_size > 0 ? first_size : 1);
  cc.reference_speed_m_s = positive(rd, c + "/reference_speed_m_s", 1, 1e6);
  cc.flow.density_kg_m3 = positive(rd, c + "/density_kg_m3", 1, 1e6);
  const bool has_re = rd.has(c + "/reynolds_number"), has_nu = rd.has(c + "/viscosity_m2_s");
  if (has_re == has_nu)
    rd.fail(c + (has_re ? "/viscosity_m2_s" : "/reynolds_number"),
            "give the Reynolds number U L / nu or the kinematic viscosity, " +
                std::string(has_re ? "not both" : "one of them"));
  if (has_re) {
    cc.reynolds_number = positive(rd, c + "/reynolds_number", 100, 1e6);
    cc.flow.viscosity_m2_s =
        cc.reference_speed_m_s * cc.reference_length_m / std::max(cc.reynolds_number, 1e-300);
  } else if (has_nu) {
    cc.flow.viscosity_m2_s = positive(rd, c + "/viscosity_m2_s", 1e-2, 1e6);
    cc.reynolds_number =
        cc.reference_speed_m_s * cc.reference_length_m / std::max(cc.flow.viscosity_m2_s, 1e-300);
  }
  Real u = cc.reference_speed_m_s, v = 0;
  if (pair_of(rd, c + "/far_field_m_s", u, v, false)) {
    cc.far_field_m_s = Eigen::Vector2d(u, v);
    if (!(cc.far_field_m_s.norm() <= 1e6))
      rd.fail(c + "/far_field_m_s", "the far-field speed must be at most 1e6 m/s");
  } else
    cc.far_field_m_s = Eigen::Vector2d(cc.reference_speed_m_s, 0);
  const Eigen::Vector2d uinf = cc.far_field_m_s;
  cc.flow.far_field = [uinf](Real) { return uinf; };

  // grid
  Real x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  const bool has_x = pair_of(rd, c + "/domain/x_m", x0, x1, true);
  const bool has_y = pair_of(rd, c + "/domain/y_m", y0, y1, true);
  if (!rd.has(c + "/domain/x_m"))
    rd.fail(c + "/domain/x_m", "required: the domain's extent along x [m]");
  if (!rd.has(c + "/domain/y_m"))
    rd.fail(c + "/domain/y_m", "required: the domain's extent along y [m]");
  cc.cells_per_length = positive(rd, c + "/cells_per_length", 16, 1e6);
  const Real h = cc.reference_length_m / cc.cells_per_length;
  cc.flow.h_m = h;
  bool grid_ok = has_x && has_y && h > 0 && std::isfinite(h);
  for (int d = 0; d < 2 && grid_ok; ++d) {
    const Real len = d == 0 ? x1 - x0 : y1 - y0;
    const double n = std::round(len / h);
    const std::string ptr = c + (d == 0 ? "/domain/x_m" : "/domain/y_m");
    if (!(n >= kMinCellsPerDirection && n <= kMaxCellsPerDirection)) {
      rd.fail(ptr, "gives " + fmt(n) + " cells of h = " + fmt(h) + " m (reference length / " +
                       "cells_per_length); the solver takes " +
                       std::to_string(kMinCellsPerDirection) + " to " +
                       std::to_string(kMaxCellsPerDirection) + " cells per direction");
      grid_ok = false;
    } else {
      cc.flow.cells[static_cast<std::size_t>(d)] = static_cast<int>(n);
    }
  }
  if (grid_ok &&
      static_cast<double>(cc.flow.cells[0]) * static_cast<double>(cc.flow.cells[1]) > kMaxCells) {
    rd.fail(c + "/cells_per_length", "the grid of " + std::to_string(cc.flow.cells[0]) + " x " +
                                         std::to_string(cc.flow.cells[1]) +
                                         " cells is above the limit of 2^26 cells");
    grid_ok = false;
  }
  cc.flow.origin_m = cfd::VecD<2>(x0, y0);
  // the domain as the grid has it (whole cells from the lower corner)
  const Real gx1 = x0 + cc.flow.cells[0] * h, gy1 = y0 + cc.flow.cells[1] * h;

  cc.flow.sponge_width_m = rd.num_or(c + "/sponge_width_m", 2 * cc.reference_length_m);
  const Real sp = cc.flow.sponge_width_m;
  if (!(sp >= 0))
    rd.fail(c + "/sponge_width_m", "must not be negative");
  if (sp == 0 && uinf.norm() > 0)
    rd.fail(c + "/sponge_width_m", "a far field of " + fmt(uinf.norm()) +
                                       " m/s needs a sponge layer to impose it (the box is "
                                       "periodic)");
  if (grid_ok && sp > 0 && sp < 2 * h)
    rd.fail(c + "/sponge_width_m",
            "a sponge of " + fmt(sp) + " m is thinner than two cells (h = " + fmt(h) + " m)");
  const bool sponge_fits = grid_ok && 2 * sp < std::min(gx1 - x0, gy1 - y0);
  if (grid_ok && !sponge_fits)
    rd.fail(c + "/sponge_width_m", "two sponge layers of " + fmt(sp) +
                                       " m do not fit in the domain of " + fmt(gx1 - x0) + " x " +
                                       fmt(gy1 - y0) + " m: widen the domain or thin the sponge");
  // 0 leaves the solver's default, 0.1 w / U (cfd/navier_stokes.hpp)
  cc.flow.sponge_time_s = rd.num_or(c + "/sponge_time_s", 0);
  if (rd.has(c + "/sponge_time_s") &&
      !(cc.flow.sponge_time_s > 0 && std::isfinite(cc.flow.sponge_time_s)))
    rd.fail(c + "/sponge_time_s", "must be a positive time [s]");
  else if (rd.has(c + "/sponge_time_s") && sp == 0)
    rd.fail(c + "/sponge_time_s", "has no sponge to act in (/cfd/sponge_width_m is 0)");
  // what the sponge relaxes: the velocity (the solver's default) or the vorticity
  // (FlowConfig::vorticity_sponge, docs/CFD.md "Vorticity sponge")
  const std::string sponge_kind = rd.str_or(c + "/sponge_kind", "velocity");
  if (sponge_kind == "vorticity")
    cc.flow.vorticity_sponge = true;
  else if (sponge_kind != "velocity")
    rd.fail(c + "/sponge_kind", "must be velocity or vorticity, not " + sponge_kind);
  if (rd.has(c + "/sponge_kind") && sp == 0)
    rd.fail(c + "/sponge_kind", "has no sponge to act in (/cfd/sponge_width_m is 0)");
  // the solver's default, the pressure increment; false: the plain projection of results
  // before 2026-12-21 (docs/CFD.md "Time splitting at the body")
  cc.flow.incremental_pressure = rd.bool_or(c + "/incremental_pressure", true);
  cc.flow.cfl = rd.num_or(c + "/cfl", 0.5);
  if (!(cc.flow.cfl > 0 && cc.flow.cfl <= 10))
    rd.fail(c + "/cfl", "must lie in (0, 10] (the scheme is stable to about 1)");
  const Real threads = rd.num_or(c + "/threads", 1);
  if (!(threads >= 1 && threads <= 64) || threads != std::floor(threads))
    rd.fail(c + "/threads", "must be an integer in [1, 64]");
  else
    cc.flow.threads = static_cast<int>(threads);
  Real body_speed = 0;
  for (const auto &b : cc.bodies)
    body_speed = std::max(body_speed, b.max_speed_m_s);
  cc.flow.reference_speed_m_s = std::max({cc.reference_speed_m_s, uinf.norm(), body_speed});

  // bodies inside the domain, out of the sponge, resolved by the grid
  for (std::size_t i = 0; i < cc.bodies.size() && grid_ok && sponge_fits; ++i) {
    const CfdBodyConfig &b = cc.bodies[i];
    const std::string bp = c + "/bodies/" + std::to_string(i);
    const ShapeSizes &sz = sizes[i];
    if (!(sz.size > 0))
      continue;
    const Real r = b.reach_m + h; // the mask's band reaches a cell further
    const Eigen::Vector2d lo(x0 + sp, y0 + sp), hi(gx1 - sp, gy1 - sp);
    if (b.position_m.x() - r < lo.x() || b.position_m.x() + r > hi.x() ||
        b.position_m.y() - r < lo.y() || b.position_m.y() + r > hi.y())
      rd.fail(bp + "/position_m",
              "the body reaches " + fmt(b.reach_m) + " m from (" + fmt(b.position_m.x()) + ", " +
                  fmt(b.position_m.y()) + ") m over its motion, outside the flow region [" +
                  fmt(lo.x()) + ", " + fmt(hi.x()) + "] x [" + fmt(lo.y()) + ", " + fmt(hi.y()) +
                  "] m (the domain without its sponge layers)");
    if (sz.thickness / h < kMinCellsAcrossThickness)
      rd.fail(
          bp + "/shape/" + sz.thickness_key,
          "the body is " + fmt(sz.thickness / h) + " cells thick (h = " + fmt(h) +
              " m); it needs at least " + fmt(kMinCellsAcrossThickness) +
              ": raise /cfd/cells_per_length to " +
              fmt(std::ceil(kMinCellsAcrossThickness * cc.cells_per_length * h / sz.thickness)));
    if (sz.size / h < kMinCellsAlongSize)
      rd.fail(bp + "/shape/" + sz.size_key,
              "the body spans " + fmt(sz.size / h) + " cells (h = " + fmt(h) +
                  " m); it needs at least " + fmt(kMinCellsAlongSize) +
                  ": raise /cfd/cells_per_length to " +
                  fmt(std::ceil(kMinCellsAlongSize * cc.cells_per_length * h / sz.size)));
  }

  // time
  cc.duration_s = positive(rd, c + "/duration_s", 1, 1e9);
  if (rd.has(c + "/output_times_s")) {
    cc.output_times_s = rd.nums(c + "/output_times_s");
    if (cc.output_times_s.size() > kMaxOutputs)
      rd.fail(c + "/output_times_s", "at most " + std::to_string(kMaxOutputs) + " field outputs");
    std::set<Real> seen;
    for (std::size_t i = 0; i < cc.output_times_s.size(); ++i) {
      const Real t = cc.output_times_s[i];
      if (!(t >= 0 && t <= cc.duration_s))
        rd.fail(c + "/output_times_s/" + std::to_string(i),
                "must lie in [0, duration_s = " + fmt(cc.duration_s) + " s]");
      else if (!seen.insert(t).second)
        rd.fail(c + "/output_times_s/" + std::to_string(i), "names " + fmt(t) + " s twice");
    }
    std::sort(cc.output_times_s.begin(), cc.output_times_s.end());
  }
  cc.sample_interval_s = rd.num_or(c + "/sample_interval_s", cc.duration_s / 2000);
  if (!(cc.sample_interval_s >= 0))
    rd.fail(c + "/sample_interval_s", "must not be negative (0: every time step)");
  else if (cc.sample_interval_s == 0) {
    // every time step: bounded by the estimated steps
    const Real steps =
        cfd::estimate_flow(cc.flow, cc.duration_s, 1.5 * cc.flow.reference_speed_m_s).steps;
    if (steps > kMaxRows)
      rd.fail(c + "/sample_interval_s",
              "0 (every step) gives about " + fmt(steps) +
                  " time-series rows; at most 1e5 (an interval of at least " +
                  fmt(cc.duration_s / kMaxRows) + " s)");
  } else if (cc.duration_s / cc.sample_interval_s > kMaxRows)
    rd.fail(c + "/sample_interval_s",
            "gives " + fmt(cc.duration_s / cc.sample_interval_s) +
                " time-series rows; at most 1e5 (an interval of at least " +
                fmt(cc.duration_s / kMaxRows) + " s)");

  // the control-volume box of the momentum balance: in the flow region, out of the sponge
  if (rd.has(c + "/control_volume")) {
    const std::string cv = c + "/control_volume";
    Real a0 = 0, a1 = 0, b0 = 0, b1 = 0;
    const bool ok_x = pair_of(rd, cv + "/x_m", a0, a1, true);
    const bool ok_y = pair_of(rd, cv + "/y_m", b0, b1, true);
    if (!rd.has(cv + "/x_m") || !rd.has(cv + "/y_m"))
      rd.fail(cv, "needs x_m and y_m, each [lower, upper] in m");
    if (ok_x && ok_y && grid_ok) {
      cc.control_volume = true;
      cc.control_volume_box = {cfd::VecD<2>(a0, b0), cfd::VecD<2>(a1, b1)};
      if (a0 < x0 + sp || a1 > gx1 - sp)
        rd.fail(cv + "/x_m", "the box must lie in the flow region [" + fmt(x0 + sp) + ", " +
                                 fmt(gx1 - sp) + "] m (the domain without its sponge layers)");
      if (b0 < y0 + sp || b1 > gy1 - sp)
        rd.fail(cv + "/y_m", "the box must lie in the flow region [" + fmt(y0 + sp) + ", " +
                                 fmt(gy1 - sp) + "] m (the domain without its sponge layers)");
      if (a1 - a0 < 4 * h || b1 - b0 < 4 * h)
        rd.fail(cv, "the box must span at least 4 cells (h = " + fmt(h) + " m) each way");
    }
  }
}

} // namespace wb
