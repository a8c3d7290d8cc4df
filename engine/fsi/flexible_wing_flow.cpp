#include "fsi/flexible_wing_flow.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>

namespace wb {

using V2 = Eigen::Vector2d;

namespace {

[[noreturn]] void bad(const std::string &field, const std::string &message) {
  throw SimError(ErrorKind::kInvalidInput, "/flexible_wing/" + field, message);
}

V2 rotate(Real a, const V2 &x) {
  const Real c = std::cos(a), s = std::sin(a);
  return {c * x.x() - s * x.y(), s * x.x() + c * x.y()};
}
V2 perp(const V2 &x) { return {-x.y(), x.x()}; } // quarter turn anticlockwise
Real cross(const V2 &a, const V2 &b) { return a.x() * b.y() - a.y() * b.x(); }

// quintic blend s(x) = 10 x^3 - 15 x^4 + 6 x^5 on [0, 1] with its x-derivatives (C2 ends)
Jet blend(Real x) {
  if (x <= 0)
    return {0, 0, 0};
  if (x >= 1)
    return {1, 0, 0};
  return {x * x * x * (10 + x * (-15 + 6 * x)), 30 * x * x * (1 - x) * (1 - x),
          60 * x * (1 - x) * (1 - 2 * x)};
}

// body-axis (x forward, z down) velocity to the global plane (X forward, Y up)
V2 body_to_global(Real theta, Real u, Real w) { return rotate(theta, V2(u, -w)); }

} // namespace

struct FlexibleWingFlow::Kin {
  V2 x_le, v_le, a_le;        // leading edge [m, m/s, m/s^2]
  V2 e_s, e_c;                // stroke direction (= beam e_y) and clamp chord direction
  Real g = 0, g1 = 0, g2 = 0; // angle of e_s from X and its rates [rad, rad/s, rad/s^2]
  Real zeta = 0;              // stroke angle [rad]
  Real tau = 0;
};

Real FlexibleWingFlow::cycle_steps(const FlexibleWingSetup &S, const FlapControls &c) {
  const Real U = 2 * kPi * S.frequency_hz * S.r2_m * c.amplitude_rad;
  const Real h = S.chord_m / S.cells_per_chord;
  // advective: the speed bound 2 U at the target CFL; viscous: the explicit limit of the
  // solver's default viscous number 0.5, dt nu 2 dim / h^2 = 0.5 (cfd/navier_stokes.hpp)
  const Real dt = std::min(S.cfl * h / (2 * U), 0.5 * h * h / (4 * S.air_viscosity_m2_s));
  return std::ceil(1 / (S.frequency_hz * dt));
}

Jet FlexibleWingFlow::flapping_angle(Real t_s, Real frequency_hz, Real K, const FlapControls &c) {
  // seed 001 eq. 2.1
  const Real a = 2 * kPi * frequency_hz, A = std::asin(K);
  const Real co = std::cos(a * t_s), si = std::sin(a * t_s);
  const Real D = 1 - K * K * co * co;
  const Real g = std::asin(K * co) / A;
  const Real g1 = -K * a * si / (A * std::sqrt(D));
  const Real g2 = -K * a * a * co * (1 - K * K) / (A * D * std::sqrt(D));
  return {c.amplitude_rad * g + c.offset_rad, c.amplitude_rad * g1, c.amplitude_rad * g2};
}

FlexibleWingFlow::FlexibleWingFlow(const FlexibleWingSetup &setup, const FlapControls &controls)
    : setup_(setup), from_(controls), to_(controls) {
  const auto &S = setup_;
  auto positive = [](Real v) { return v > 0 && std::isfinite(v); };
  if (!positive(S.frequency_hz))
    bad("frequency_hz", "must be positive");
  if (!positive(S.chord_m))
    bad("chord_m", "must be positive");
  if (!positive(S.wing_length_m))
    bad("wing_length_m", "must be positive");
  if (!positive(S.r2_m) || S.r2_m > S.wing_length_m)
    bad("r2_m", "must be positive and at most the wing length");
  if (S.wings < 1 || S.wings > 2)
    bad("wings", "must be 1 or 2");
  if (!(S.K > 0 && S.K < 1))
    bad("K", "must lie in (0, 1)");
  if (!positive(S.air_density_kg_m3))
    bad("air_density_kg_m3", "must be positive");
  if (!positive(S.air_viscosity_m2_s))
    bad("air_viscosity_m2_s", "must be positive");
  if (!positive(S.mass_kg))
    bad("mass_kg", "must be positive");
  if (!positive(S.Iyy_kg_m2))
    bad("Iyy_kg_m2", "must be positive");
  if (!(S.gravity_m_s2 >= 0))
    bad("gravity_m_s2", "must not be negative");
  if (!positive(controls.amplitude_rad) || controls.amplitude_rad > kPi / 2)
    bad("controls/amplitude_deg", "must lie in (0, 90] deg");
  if (!(std::abs(controls.stroke_plane_rad) <= kPi / 2))
    bad("controls/stroke_plane_deg", "must lie in [-90, 90] deg");
  if (!(std::abs(controls.offset_rad) <= kPi / 2))
    bad("controls/offset_deg", "must lie in [-90, 90] deg");
  if (S.cells_per_chord < 8 || S.cells_per_chord > 256)
    bad("cells_per_chord", "must lie in [8, 256]");
  if (!(S.cfl > 0 && S.cfl <= 1))
    bad("cfl", "must lie in (0, 1]");
  if (!(S.sponge_time_s >= 0 && S.sponge_time_s <= 1))
    bad("sponge_time_s", "must lie in [0, 1] s (0: the solver's default)");
  if (!(S.tolerance > 0))
    bad("tolerance", "must be positive");
  if (S.max_subiterations < 1 || S.max_subiterations > 1000)
    bad("max_subiterations", "must lie in [1, 1000]");
  if (!(S.initial_relaxation > 0 && S.initial_relaxation <= 1))
    bad("initial_relaxation", "must lie in (0, 1]");
  if (S.elements < 2 || S.elements > 128)
    bad("elements", "must lie in [2, 128]");
  if (!(S.hinge_height_fraction > 0.2 && S.hinge_height_fraction < 0.9))
    bad("hinge_height_fraction", "must lie in (0.2, 0.9)");

  // scales (seed 001 §2.1, eq. A3)
  auto &sc = scales_;
  const Real c = S.chord_m, f = S.frequency_hz;
  sc.reference_velocity_m_s = 2 * kPi * f * S.r2_m * controls.amplitude_rad;
  const Real U = sc.reference_velocity_m_s;
  sc.reynolds = U * c / S.air_viscosity_m2_s;
  sc.reduced_frequency = reduced_frequency(f, c, U);
  sc.weight_N = S.mass_kg * S.gravity_m_s2;
  sc.h_m = c / S.cells_per_chord;
  sc.mask_thickness_m = S.mask_thickness_cells * sc.h_m;
  sc.cells_x = static_cast<int>(std::lround(S.domain_width_chords * S.cells_per_chord / 2.0) * 2);
  sc.cells_y = static_cast<int>(std::lround(S.domain_height_chords * S.cells_per_chord / 2.0) * 2);
  const Real stroke_chords = 2 * S.r2_m * controls.amplitude_rad / c;
  if (S.domain_width_chords < stroke_chords + 2 * S.sponge_chords + 3)
    bad("domain_width_chords", "must hold the stroke (" + std::to_string(stroke_chords) +
                                   " chords), both sponges and 3 chords");
  if (S.domain_height_chords < 2 * S.sponge_chords + 4)
    bad("domain_height_chords", "must hold both sponges and 4 chords");
  if (static_cast<double>(sc.cells_x) * sc.cells_y > 6.7e7)
    bad("cells_per_chord", "the grid exceeds 6.7e7 cells");
  const Real steps = cycle_steps(S, controls);
  if (!(steps <= kMaxStepsPerCycle))
    bad("cfl", "gives " + std::to_string(steps) + " steps per cycle, more than " +
                   std::to_string(kMaxStepsPerCycle) + " (raise cfl or lower cells_per_chord)");
  sc.steps_per_cycle = static_cast<int>(steps);
  sc.dt_s = 1 / (f * sc.steps_per_cycle);

  // flow
  cfd::FlowConfig<2> fc;
  fc.cells = {sc.cells_x, sc.cells_y};
  fc.h_m = sc.h_m;
  const V2 hinge0 = V2(S.hinge_forward_m, S.hinge_above_m);
  fc.origin_m =
      hinge0 - V2(0.5 * sc.cells_x * sc.h_m, S.hinge_height_fraction * sc.cells_y * sc.h_m);
  fc.density_kg_m3 = S.air_density_kg_m3;
  fc.viscosity_m2_s = S.air_viscosity_m2_s;
  fc.sponge_width_m = S.sponge_chords * c;
  fc.sponge_time_s = S.sponge_time_s;
  fc.vorticity_sponge = S.vorticity_sponge;
  fc.reference_speed_m_s = U;
  fc.far_field = [this](Real) { return wind_; };
  fc.cfl = S.cfl;
  fc.threads = std::max(1, S.threads);
  // the whole smoothing band inside the chord's 4-cell mask, as in every recorded seed 001
  // result (tests/validation/recorded/flexible_wing.md); the solver's default is 0.5
  fc.mask_offset = 1;
  // and the plain projection, as in every recorded seed 001 result (the solver's default is the
  // pressure increment, which removes a first-order-in-dt slip at the boundary: docs/CFD.md
  // "Time splitting at the body"); the time step here is fixed per cycle, so the slip is a
  // fixed fraction of it
  fc.incremental_pressure = false;
  flow_ = std::make_unique<cfd::FlowSolver<2>>(fc);
  if (sc.mask_thickness_m < flow_->min_solid_thickness() * (1 - 1e-12))
    bad("mask_thickness_cells", "must be at least 4 cells (the solid mask's minimum)");
  const int nodes = S.elements + 1;
  chord_ = std::make_unique<cfd::ChordBody2>(nodes, sc.mask_thickness_m, "wing");
  chord_saved_ = std::make_unique<cfd::ChordBody2>(*chord_);
  line_x_.assign(static_cast<std::size_t>(nodes), V2::Zero());
  line_v_ = next_x_ = next_v_ = line_x_;
  load_.assign(static_cast<std::size_t>(nodes), 0.0);
  normal_.assign(static_cast<std::size_t>(nodes), V2(0, 1));

  // wing structure
  if (S.flexible) {
    if (!positive(S.thickness_over_chord))
      bad("thickness_over_chord", "must be positive");
    if (!positive(S.wing_density_kg_m3))
      bad("wing_density_kg_m3", "must be positive");
    if (S.spectral_radius != 1)
      bad("spectral_radius", "must be 1 (Newmark's average acceleration: the coupling's "
                             "candidate velocities use its relation)");
    sc.pi0 = beam_pi0(S.wing_density_kg_m3 / S.air_density_kg_m3, S.thickness_over_chord,
                      sc.reduced_frequency);
    if (S.youngs_modulus_Pa > 0) {
      sc.youngs_modulus_Pa = S.youngs_modulus_Pa;
    } else {
      if (!positive(S.frequency_ratio) || S.frequency_ratio > 10)
        bad("frequency_ratio", "must lie in (0, 10] (or give youngs_modulus_Pa)");
      // f / f1 scales as E^-1/2
      const Real r1 =
          frequency_ratio(sc.pi0, beam_pi1(1e9, S.thickness_over_chord, S.air_density_kg_m3, U));
      sc.youngs_modulus_Pa = 1e9 * (r1 / S.frequency_ratio) * (r1 / S.frequency_ratio);
    }
    sc.pi1 = beam_pi1(sc.youngs_modulus_Pa, S.thickness_over_chord, S.air_density_kg_m3, U);
    sc.frequency_ratio = frequency_ratio(sc.pi0, sc.pi1);
    BeamParams bp;
    bp.elements = S.elements;
    bp.pi0 = sc.pi0;
    bp.pi1 = sc.pi1;
    bp.spectral_radius = S.spectral_radius;
    bp.dtau = f * sc.dt_s;
    beam_ = std::make_unique<ChordwiseBeam>(bp);
    const int n = beam_->dof_count();
    d_.setZero(n);
    d_prev_ = r_ = r_prev_it_ = v0_ = vn_ = d_;
  } else {
    const auto &p = S.pitch_schedule_rad;
    if (p.size() < 3)
      bad("pitch_schedule_deg", "a rigid wing needs a pitch schedule of at least 3 samples");
    std::vector<Real> t(p.size());
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (!std::isfinite(p[k]) || std::abs(p[k]) > kPi / 2)
        bad("pitch_schedule_deg/" + std::to_string(k), "must lie in [-90, 90] deg");
      t[k] = static_cast<Real>(k) / static_cast<Real>(p.size());
    }
    schedule_.emplace(t, p, 1.0);
  }

  // initial state: at rest, the chord at t = 0
  const Kin k0 = kinematics(0);
  if (beam_) {
    DriveState dr;
    dr.d2h = k0.a_le.dot(k0.e_s) / (c * f * f);
    dr.d2theta = k0.g2 / (f * f);
    beam_->set_quasi_static_state(dr, {});
    beam_saved_ = std::make_unique<ChordwiseBeam>(*beam_);
    for (int i = 0; i < nodes; ++i) {
      d_[2 * i] = beam_->deflection(i);
      d_[2 * i + 1] = beam_->slope(i);
    }
    v0_.setZero();
  }
  chord_line(k0, line_x_, line_v_, 0);
  chord_->set_line(line_x_, line_v_);
  flow_->add_body(chord_.get(), true);
  flow_cp_ = std::make_unique<cfd::FlowSolver<2>::Checkpoint>();
  building_samples_.reserve(static_cast<std::size_t>(sc.steps_per_cycle));
  cycle_samples_.reserve(static_cast<std::size_t>(sc.steps_per_cycle));
  building_chords_.assign(static_cast<std::size_t>(sc.steps_per_cycle), line_x_);
  cycle_chords_ = building_chords_;
}

FlexibleWingFlow::~FlexibleWingFlow() = default;

Real FlexibleWingFlow::time() const { return flow_->time(); }

FlapControls FlexibleWingFlow::controls() const { return to_; }

void FlexibleWingFlow::set_controls(const FlapControls &c, Real ramp_cycles) {
  // the blend in progress, frozen at now, is the new start
  const Real t = time();
  const Real x = ramp_s_ > 0 ? (t - ramp_start_s_) / ramp_s_ : 1;
  const Real s = blend(x).v;
  FlapControls now;
  now.amplitude_rad = from_.amplitude_rad + s * (to_.amplitude_rad - from_.amplitude_rad);
  now.stroke_plane_rad =
      from_.stroke_plane_rad + s * (to_.stroke_plane_rad - from_.stroke_plane_rad);
  now.offset_rad = from_.offset_rad + s * (to_.offset_rad - from_.offset_rad);
  from_ = now;
  to_ = c;
  ramp_start_s_ = t;
  ramp_s_ = std::max<Real>(0, ramp_cycles) / setup_.frequency_hz;
}

void FlexibleWingFlow::set_body(const BodyPlaneState &s, BodyMode mode) {
  body_ = s;
  mode_ = mode;
  const V2 V = body_to_global(s.theta_rad, s.u_m_s, s.w_m_s);
  V2 a;
  Real qd = 0;
  if (mode == BodyMode::kPrescribed) {
    a = s.q_rad_s * perp(V);
  } else { // the loads of the last step (the lag of the explicit body update)
    a = V2(sample_.force_X_N, sample_.force_Y_N) / setup_.mass_kg - V2(0, setup_.gravity_m_s2);
    qd = sample_.M_N_m / setup_.Iyy_kg_m2;
  }
  body_accel_[0] = a.x();
  body_accel_[1] = a.y();
  body_accel_[2] = qd;
  // the chord where the new state puts it now: the next step moves it from there
  chord_line(kinematics(time()), line_x_, line_v_, setup_.frequency_hz * time());
}

void FlexibleWingFlow::set_wind(const V2 &wind_m_s) {
  flow_->add_uniform_velocity(wind_m_s - wind_);
  wind_ = wind_m_s;
}

FlexibleWingFlow::Kin FlexibleWingFlow::kinematics(Real t) const {
  const auto &S = setup_;
  Kin k;
  k.tau = S.frequency_hz * t;
  // controls blended from from_ to to_
  const Real x = ramp_s_ > 0 ? (t - ramp_start_s_) / ramp_s_ : 1;
  const Jet b = blend(x);
  const Real bs1 = ramp_s_ > 0 ? b.d1 / ramp_s_ : 0,
             bs2 = ramp_s_ > 0 ? b.d2 / (ramp_s_ * ramp_s_) : 0;
  auto mix = [&](Real a0, Real a1) {
    return Jet{a0 + b.v * (a1 - a0), bs1 * (a1 - a0), bs2 * (a1 - a0)};
  };
  const Jet Z = mix(from_.amplitude_rad, to_.amplitude_rad);
  const Jet beta = mix(from_.stroke_plane_rad, to_.stroke_plane_rad);
  const Jet off = mix(from_.offset_rad, to_.offset_rad);
  FlapControls unit;
  unit.amplitude_rad = 1;
  unit.offset_rad = 0;
  const Jet g = flapping_angle(t, S.frequency_hz, S.K, unit); // eq. 2.1 with Z = 1
  const Jet zeta{Z.v * g.v + off.v, Z.d1 * g.v + Z.v * g.d1 + off.d1,
                 Z.d2 * g.v + 2 * Z.d1 * g.d1 + Z.v * g.d2 + off.d2};
  k.zeta = zeta.v;
  const Real h = zeta.v * S.r2_m, h1 = zeta.d1 * S.r2_m, h2 = zeta.d2 * S.r2_m;
  // body at t: body_ is at the current step's end state of the caller's choosing
  const Real th = body_.theta_rad, q = body_.q_rad_s;
  const V2 V = body_to_global(th, body_.u_m_s, body_.w_m_s);
  const V2 A(body_accel_[0], body_accel_[1]);
  const Real qd = body_accel_[2];
  k.g = th - beta.v;
  k.g1 = q - beta.d1;
  k.g2 = qd - beta.d2;
  k.e_s = V2(std::cos(k.g), std::sin(k.g));
  k.e_c = V2(std::sin(k.g), -std::cos(k.g));
  const V2 rh = rotate(th, V2(S.hinge_forward_m, S.hinge_above_m));
  const V2 xcg(body_.x_m, body_.y_m);
  k.x_le = xcg + rh + h * k.e_s;
  k.v_le = V + q * perp(rh) + h1 * k.e_s - h * k.g1 * k.e_c;
  k.a_le = A + qd * perp(rh) - q * q * rh + h2 * k.e_s - 2 * h1 * k.g1 * k.e_c - h * k.g2 * k.e_c -
           h * k.g1 * k.g1 * k.e_s;
  return k;
}

void FlexibleWingFlow::chord_line(const Kin &k, std::vector<V2> &x, std::vector<V2> &v,
                                  Real tau) const {
  const auto &S = setup_;
  const Real c = S.chord_m, f = S.frequency_hz;
  const int nodes = S.elements + 1;
  const Real dx = c / S.elements;
  // flexible: the chord turns by psi = atan(dv/dx) along its length (inextensible; small
  // deflections give eta = v), the trapezoid rule over each element with the nodal slopes
  Real xi = 0, eta = 0, xi1 = 0, eta1 = 0;
  Real cp = 1, sp = 0, w1 = 0; // cos, sin and rate of psi at the previous node
  for (int i = 0; i < nodes; ++i) {
    if (beam_) {
      const Real sl = d_[2 * i + 1], sl1 = v0_[2 * i + 1] * f; // slope and its rate [1/s]
      const Real psi = std::atan(sl), psi1 = sl1 / (1 + sl * sl);
      const Real c1 = std::cos(psi), s1 = std::sin(psi);
      if (i > 0) {
        xi += 0.5 * dx * (cp + c1);
        eta += 0.5 * dx * (sp + s1);
        xi1 -= 0.5 * dx * (sp * w1 + s1 * psi1);
        eta1 += 0.5 * dx * (cp * w1 + c1 * psi1);
      }
      cp = c1;
      sp = s1;
      w1 = psi1;
      normal_[static_cast<std::size_t>(i)] = V2(-s1, c1); // in (e_c, e_y)
    } else {
      const Jet d = schedule_->eval(tau);
      const Real s = i * dx;
      xi = s * std::cos(d.v);
      eta = s * std::sin(d.v);
      xi1 = -s * std::sin(d.v) * d.d1 * f;
      eta1 = s * std::cos(d.v) * d.d1 * f;
    }
    x[static_cast<std::size_t>(i)] = k.x_le + xi * k.e_c + eta * k.e_s;
    v[static_cast<std::size_t>(i)] =
        k.v_le + xi1 * k.e_c + eta1 * k.e_s + xi * k.g1 * k.e_s - eta * k.g1 * k.e_c;
  }
}

bool FlexibleWingFlow::fail(const std::string &why) {
  failure_ = why + " (t = " + std::to_string(time()) + " s, cycle " +
             std::to_string(time() * setup_.frequency_hz) + ")";
  return false;
}

bool FlexibleWingFlow::step() {
  if (!failure_.empty())
    return false;
  const auto &S = setup_;
  const Real dt = scales_.dt_s, f = S.frequency_hz, c = S.chord_m;
  const Real dtau = f * dt;
  const Real t0 = time(), t1 = t0 + dt;
  const int nodes = S.elements + 1;
  const Real U = scales_.reference_velocity_m_s;
  const Real q_scale = S.air_density_kg_m3 * U * U; // load scale rho U^2 [Pa]

  // body to t1 (explicit: the accelerations of the last step)
  {
    auto &b = body_;
    V2 V = body_to_global(b.theta_rad, b.u_m_s, b.w_m_s);
    if (mode_ == BodyMode::kPrescribed) {
      const Real th_mid = b.theta_rad + 0.5 * dt * b.q_rad_s;
      V = body_to_global(th_mid, b.u_m_s, b.w_m_s);
      b.theta_rad += dt * b.q_rad_s;
      b.x_m += dt * V.x();
      b.y_m += dt * V.y();
      const V2 a = b.q_rad_s * perp(body_to_global(b.theta_rad, b.u_m_s, b.w_m_s));
      body_accel_[0] = a.x();
      body_accel_[1] = a.y();
      body_accel_[2] = 0;
    } else {
      V += dt * V2(body_accel_[0], body_accel_[1]);
      b.q_rad_s += dt * body_accel_[2];
      b.theta_rad += dt * b.q_rad_s;
      b.x_m += dt * V.x();
      b.y_m += dt * V.y();
      const V2 vb = rotate(-b.theta_rad, V);
      b.u_m_s = vb.x();
      b.w_m_s = -vb.y();
    }
  }
  const Kin k1 = kinematics(t1);
  DriveState drive;
  drive.d2h = k1.a_le.dot(k1.e_s) / (c * f * f);
  drive.d2theta = k1.g2 / (f * f);

  if (beam_) { // sub-iterations restart from here
    flow_->save(*flow_cp_);
    *chord_saved_ = *chord_;
  }
  Eigen::VectorXd &d = d_;
  int iterations = 0;
  Real residual = 0;
  bool converged = true;
  if (beam_) {
    *beam_saved_ = *beam_;
    for (int i = 0; i < beam_->dof_count(); ++i) {
      d_prev_[i] = beam_->dofs()[static_cast<std::size_t>(i)];
      vn_[i] = beam_->dof_rates()[static_cast<std::size_t>(i)];
    }
    // predictor: the beam under the last load
    beam_->step(dtau, drive, load_);
    for (int i = 0; i < beam_->dof_count(); ++i)
      d[i] = beam_->dofs()[static_cast<std::size_t>(i)];
  }
  Real omega = S.initial_relaxation;
  for (int it = 0;; ++it) {
    if (it > 0) {
      flow_->restore(*flow_cp_);
      *chord_ = *chord_saved_;
    }
    if (beam_) // Newmark rates of the candidate (average acceleration)
      v0_ = 2 * (d - d_prev_) / dtau - vn_;
    chord_line(k1, next_x_, next_v_, f * t1);
    chord_->set_path(t0, line_x_, line_v_, t1, next_x_, next_v_);
    const cfd::StepStatus st = flow_->step(dt);
    ++iterations;
    ++work_flow_steps_;
    if (st == cfd::StepStatus::kNonFinite)
      return fail("the flow became non-finite");
    if (st == cfd::StepStatus::kDiverged)
      return fail("the flow diverged (CFL " + std::to_string(flow_->diagnostics().cfl) + ")");
    if (st != cfd::StepStatus::kOk)
      return fail("the flow step was refused");
    // nodal load along e_y over rho U^2 (F* of seed 001 eq. A3 at the nodes)
    const auto &P = chord_->nodal_loads();
    for (int i = 0; i < nodes; ++i) {
      const Real w = (i == 0 || i == nodes - 1 ? 0.5 : 1.0) * c / S.elements;
      // the component along the deformed chord's normal (e_y for small slopes)
      const V2 &nl = normal_[static_cast<std::size_t>(i)];
      const V2 n = nl.x() * k1.e_c + nl.y() * k1.e_s;
      load_[static_cast<std::size_t>(i)] = P[static_cast<std::size_t>(i)].dot(n) / (w * q_scale);
    }
    if (!beam_)
      break;
    *beam_ = *beam_saved_;
    beam_->step(dtau, drive, load_);
    Real rr = 0;
    for (int i = 0; i < beam_->dof_count(); ++i)
      r_[i] = beam_->dofs()[static_cast<std::size_t>(i)] - d[i];
    for (int i = 0; i < nodes; ++i)
      rr += r_[2 * i] * r_[2 * i];
    residual = std::sqrt(rr / nodes);
    if (!std::isfinite(residual))
      return fail("the beam became non-finite");
    if (residual < S.tolerance)
      break;
    if (it + 1 >= S.max_subiterations) {
      converged = false;
      break;
    }
    if (it > 0) { // Aitken's dynamic relaxation
      const Real den = (r_ - r_prev_it_).squaredNorm();
      if (den > 0)
        omega = -omega * r_prev_it_.dot(r_ - r_prev_it_) / den;
      omega = std::clamp(omega, -2.0, 2.0);
    }
    r_prev_it_ = r_;
    d += omega * r_;
  }
  // accept: the line the flow saw at t1
  line_x_.swap(next_x_);
  line_v_.swap(next_v_);
  if (beam_) {
    for (int i = 0; i < beam_->dof_count(); ++i) {
      d[i] = beam_->dofs()[static_cast<std::size_t>(i)];
      v0_[i] = beam_->dof_rates()[static_cast<std::size_t>(i)];
    }
  }
  // the chord inside the domain's interior
  {
    const auto &g = flow_->grid();
    const V2 lo = flow_->config().origin_m + V2::Constant(S.sponge_chords * c + 2 * scales_.h_m);
    const V2 hi = flow_->config().origin_m + V2(g.n(0), g.n(1)) * scales_.h_m -
                  V2::Constant(S.sponge_chords * c + 2 * scales_.h_m);
    for (const V2 &p : line_x_)
      if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any())
        return fail("the wing left the domain's interior (enlarge the domain)");
  }
  // loads of the insect: n_wings R times the strip's (see the header)
  const Real span = S.wings * S.wing_length_m;
  const auto &P = chord_->nodal_loads();
  V2 F = V2::Zero();
  Real M = 0;
  const V2 xcg(body_.x_m, body_.y_m);
  for (int i = 0; i < nodes; ++i) {
    F += P[static_cast<std::size_t>(i)];
    M += cross(line_x_[static_cast<std::size_t>(i)] - xcg, P[static_cast<std::size_t>(i)]);
  }
  F *= span;
  M *= span;
  const Real th = body_.theta_rad;
  const V2 Fb = rotate(-th, F); // body axes x fwd, y up
  auto &s = sample_;
  s.t_s = t1;
  s.tau = f * t1;
  s.force_X_N = F.x();
  s.force_Y_N = F.y();
  s.X_N = Fb.x();
  s.Z_N = -Fb.y();
  s.M_N_m = M;
  s.power_W = span * flow_->loads(0).power_W;
  if (beam_) {
    s.passive_pitch_rad = beam_->fitted_chord_angle().v;
    s.te_deflection_over_chord = beam_->trailing_edge_deflection();
  } else {
    s.passive_pitch_rad = schedule_->eval(s.tau).v;
    s.te_deflection_over_chord = std::sin(s.passive_pitch_rad);
  }
  s.stroke_rad = k1.zeta;
  s.subiterations = iterations;
  s.residual = residual;
  s.cfl = flow_->diagnostics().cfl;
  // body-axis accelerations the loads give (seed 001 eqs. 2.4-2.6, the wings' mass left out)
  const Real m = S.mass_kg, g = S.gravity_m_s2;
  s.body = body_;
  const Real du = s.X_N / m - g * std::sin(th) - body_.q_rad_s * body_.w_m_s;
  const Real dw = s.Z_N / m + g * std::cos(th) + body_.q_rad_s * body_.u_m_s;
  const Real dq = M / S.Iyy_kg_m2;
  if (mode_ == BodyMode::kFree) {
    const V2 a = F / m + V2(0, -g);
    body_accel_[0] = a.x();
    body_accel_[1] = a.y();
    body_accel_[2] = dq;
  }
  if (!std::isfinite(s.X_N) || !std::isfinite(s.Z_N) || !std::isfinite(M))
    return fail("the loads became non-finite");
  ++steps_;
  ++work_steps_;
  work_max_residual_ = std::max(work_max_residual_, residual);
  if (!converged)
    ++unconverged_in_cycle_;
  const std::size_t kstep = static_cast<std::size_t>((steps_ - 1) % scales_.steps_per_cycle);
  building_samples_.push_back(s);
  building_du_[0] += du;
  building_du_[1] += dw;
  building_du_[2] += dq;
  building_chords_[kstep] = line_x_;
  if (steps_ % scales_.steps_per_cycle == 0)
    record_cycle();
  return true;
}

void FlexibleWingFlow::record_cycle() {
  const auto &v = building_samples_;
  FlexibleWingCycle cy;
  cy.cycle = static_cast<int>(cycles_.size());
  const Real n = static_cast<Real>(v.size());
  cy.pitch_min_rad = 1e300;
  cy.pitch_max_rad = -1e300;
  for (const auto &s : v) {
    cy.mean_X_N += s.X_N / n;
    cy.mean_Z_N += s.Z_N / n;
    cy.mean_M_N_m += s.M_N_m / n;
    cy.mean_force_X_N += s.force_X_N / n;
    cy.mean_force_Y_N += s.force_Y_N / n;
    cy.mean_power_W += s.power_W / n;
    cy.pitch_min_rad = std::min(cy.pitch_min_rad, s.passive_pitch_rad);
    cy.pitch_max_rad = std::max(cy.pitch_max_rad, s.passive_pitch_rad);
    cy.max_te_deflection_over_chord =
        std::max(cy.max_te_deflection_over_chord, std::abs(s.te_deflection_over_chord));
    cy.mean_subiterations += s.subiterations / n;
    cy.max_subiterations = std::max(cy.max_subiterations, s.subiterations);
    cy.max_residual = std::max(cy.max_residual, s.residual);
    cy.max_cfl = std::max(cy.max_cfl, s.cfl);
  }
  cy.unconverged_steps = unconverged_in_cycle_;
  cy.mean_du_m_s2 = building_du_[0] / n;
  cy.mean_dw_m_s2 = building_du_[1] / n;
  cy.mean_dq_rad_s2 = building_du_[2] / n;
  cycles_.push_back(cy);
  cycle_samples_ = building_samples_;
  building_samples_.clear();
  cycle_chords_.swap(building_chords_);
  unconverged_in_cycle_ = 0;
  building_du_[0] = building_du_[1] = building_du_[2] = 0;
}

bool FlexibleWingFlow::run_cycles(int n) {
  for (long long k = 0; k < static_cast<long long>(n) * scales_.steps_per_cycle; ++k)
    if (!step())
      return false;
  return true;
}

std::unique_ptr<FlexibleWingFlow::Checkpoint> FlexibleWingFlow::make_checkpoint() const {
  auto cp = std::make_unique<Checkpoint>();
  cp->chord = std::make_unique<cfd::ChordBody2>(*chord_);
  if (beam_)
    cp->beam = std::make_unique<ChordwiseBeam>(*beam_);
  save(*cp);
  return cp;
}

void FlexibleWingFlow::save(Checkpoint &cp) const {
  flow_->save(cp.flow);
  if (!cp.chord)
    cp.chord = std::make_unique<cfd::ChordBody2>(*chord_);
  else
    *cp.chord = *chord_;
  if (beam_) {
    if (!cp.beam)
      cp.beam = std::make_unique<ChordwiseBeam>(*beam_);
    else
      *cp.beam = *beam_;
  }
  cp.from = from_;
  cp.to = to_;
  cp.ramp_start_s = ramp_start_s_;
  cp.ramp_s = ramp_s_;
  cp.body = body_;
  cp.mode = mode_;
  std::copy(body_accel_, body_accel_ + 3, cp.body_accel);
  cp.wind = wind_;
  cp.line_x = line_x_;
  cp.line_v = line_v_;
  cp.load = load_;
  cp.d = d_;
  cp.v = v0_;
  cp.steps = steps_;
  cp.sample = sample_;
  cp.building_samples = building_samples_;
  cp.building_chords = building_chords_;
  cp.cycle_samples = cycle_samples_;
  cp.cycle_chords = cycle_chords_;
  cp.cycles = cycles_;
  cp.unconverged = unconverged_in_cycle_;
  std::copy(building_du_, building_du_ + 3, cp.building_du);
}

void FlexibleWingFlow::restore(const Checkpoint &cp) {
  if (!cp.chord || (beam_ && !cp.beam))
    return; // never saved: nothing to restore
  flow_->restore(cp.flow);
  *chord_ = *cp.chord;
  if (beam_)
    *beam_ = *cp.beam;
  from_ = cp.from;
  to_ = cp.to;
  ramp_start_s_ = cp.ramp_start_s;
  ramp_s_ = cp.ramp_s;
  body_ = cp.body;
  mode_ = cp.mode;
  std::copy(cp.body_accel, cp.body_accel + 3, body_accel_);
  wind_ = cp.wind;
  line_x_ = cp.line_x;
  line_v_ = cp.line_v;
  load_ = cp.load;
  d_ = cp.d;
  v0_ = cp.v;
  steps_ = cp.steps;
  sample_ = cp.sample;
  building_samples_ = cp.building_samples;
  building_chords_ = cp.building_chords;
  cycle_samples_ = cp.cycle_samples;
  cycle_chords_ = cp.cycle_chords;
  cycles_ = cp.cycles;
  unconverged_in_cycle_ = cp.unconverged;
  std::copy(cp.building_du, cp.building_du + 3, building_du_);
  failure_.clear();
}

} // namespace wb
