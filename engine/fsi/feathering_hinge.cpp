#include "fsi/feathering_hinge.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wb {

// The feathering program of one wing: the integrator sets its jet at every trial state, so
// WingMotion builds the pose, omega and alpha of exactly that state.
class SettableAngle final : public AngleProgram {
public:
  Jet eval(Real) const override { return j_; }
  void set(const Jet &j) { j_ = j; }

private:
  Jet j_;
};

FeatheringHinge::FeatheringHinge(const Wing &wing, const WingAngles &prescribed,
                                 const BodyMotion &body, const Vec3 &hinge_right_m,
                                 const AeroOptions &aero, const HingeOptions &hinge,
                                 Real frequency_hz, Real dt_s)
    : opt_(hinge), rigid_eta_(prescribed.eta), mass_kg_(wing.mass_kg()),
      com_local_m_(wing.centre_of_mass_local_m()), inertia_local_(wing.inertia_hinge_local_kg_m2()),
      dt_(dt_s) {
  if (!(dt_s > 0) || !(frequency_hz > 0))
    throw std::invalid_argument("feathering hinge: time step and frequency must be positive");
  if (!(opt_.stiffness_Nm_per_rad >= 0) || !(opt_.damping_Nms_per_rad >= 0))
    throw std::invalid_argument("feathering hinge: stiffness and damping must be >= 0");
  if (!(mass_kg_ > 0))
    throw std::invalid_argument("feathering hinge: the wing needs a mass (its pitch inertia "
                                "is what the feathering equation divides by)");
  const Real w = 2 * kPi * frequency_hz;
  acc_scale_ = w * w;
  for (PerWing &pw : wing_) {
    pw.eta_program = std::make_shared<SettableAngle>();
    WingAngles a = prescribed;
    a.eta = pw.eta_program;
    pw.motion = std::make_unique<WingMotion>(a, body, hinge_right_m);
    pw.bem = std::make_unique<BladeElementModel>(wing, aero);
  }
}

Real FeatheringHinge::residual(PerWing &w, Side side, Real t, const Jet &j, bool with_aero) {
  w.eta_program->set(j);
  w.motion->state(t, side, w.ws);
  const WingState &s = w.ws;
  if (with_aero) {
    w.bem->evaluate(s, w.ld);
    ++aero_evaluations_;
  }
  // left side: the mirrored chain turns the joint axis (wing_motion.cpp)
  const Vec3 a = s.hand * s.e_s;
  // loose: the held moment, with its added-mass part along a at the new eta'' (header)
  const Vec3 m_aero =
      with_aero ? w.ld.m_aero_hinge : Vec3(w.m_aero_fixed - j_am_ * (j.d2 - w.eta_d2_fixed) * a);
  Vec3 f_in, m_in;
  rigid_wing_inertia(s, mass_kg_, com_local_m_, inertia_local_, f_in, m_in);
  Mat3 E;
  E.col(0) = s.e_c;
  E.col(1) = s.e_s;
  E.col(2) = s.e_n;
  const Vec3 dcm = E * com_local_m_;
  Vec3 m_ext = m_aero;
  if (opt_.gravity)
    m_ext += dcm.cross(Vec3(0, 0, -mass_kg_ * kGravity_m_s2)); // a_2, seed 000 eq. 6
  if (disturbance_.active(t))
    m_ext += dcm.cross(disturbance_.force_N); // M_p, seed 000 eq. 14 about the hinge
  const Real T_eta = -opt_.stiffness_Nm_per_rad * (j.v - opt_.rest_angle_rad) -
                     opt_.damping_Nms_per_rad * j.d1; // seed 000 eq. 2
  // (1): M_j = I alpha + omega x I omega + m d x a_h - M_ext; passive about a: a.M_j = T_eta
  w.m_joint = m_in - m_ext;
  w.J = a.dot(E * inertia_local_ * E.transpose() * a);
  return a.dot(w.m_joint) - T_eta;
}

bool FeatheringHinge::solve(PerWing &w, Side side, Real t, bool with_aero, const Jet &prev,
                            Real dt) {
  // Newmark average acceleration: eta and eta' at t from the unknown eta''(t) = x
  auto jet_of = [&](Real x) {
    if (dt == 0)
      return Jet{prev.v, prev.d1, x};
    return Jet{prev.v + dt * prev.d1 + 0.25 * dt * dt * (prev.d2 + x),
               prev.d1 + 0.5 * dt * (prev.d2 + x), x};
  };
  const char *wing = side == Side::kRight ? "right" : "left";
  const Real k_eff =
      0.25 * dt * dt * opt_.stiffness_Nm_per_rad + 0.5 * dt * opt_.damping_Nms_per_rad;
  Real x0 = prev.d2, r0 = residual(w, side, t, jet_of(x0), with_aero);
  int evals = 1;
  const Real tangent = w.J + k_eff; // structural tangent dr/dx (the air adds to it)
  // a sign change brackets the root: [lo, hi] with r(lo) < 0 < r(hi) (r grows with x)
  Real lo = -std::numeric_limits<Real>::infinity(), hi = -lo;
  auto bracket = [&](Real x, Real r) {
    if (r < 0)
      lo = std::max(lo, x);
    else
      hi = std::min(hi, x);
  };
  bracket(x0, r0);
  Real x1 = x0 - r0 / tangent;
  for (;;) {
    if (!std::isfinite(x1) || !std::isfinite(r0)) {
      failure_ =
          "feathering balance not finite at t = " + std::to_string(t) + " s (" + wing + " wing)";
      return false;
    }
    const Real r1 = residual(w, side, t, jet_of(x1), with_aero);
    ++evals;
    bracket(x1, r1);
    const Real tol = opt_.iteration_tolerance * (std::abs(x1) + acc_scale_);
    // accepted when the residual is small against the tangent's scale, or when the bracket
    // has closed on a jump of the quasi-steady moment (then no smaller residual exists)
    if (std::abs(r1) <= tol * tangent || (hi - lo) <= tol) {
      w.eta = jet_of(x1); // x1 is the last one evaluated: state and loads belong to it
      last_iterations_ += evals;
      return true;
    }
    if (evals >= opt_.max_iterations) {
      failure_ = "feathering balance did not converge in " + std::to_string(evals) +
                 " evaluations at t = " + std::to_string(t) + " s (" + wing + " wing, residual " +
                 std::to_string(r1) + " N m)";
      return false;
    }
    Real x2 = r1 == r0 ? x1 - r1 / tangent : x1 - r1 * (x1 - x0) / (r1 - r0);
    if (std::isfinite(lo) && std::isfinite(hi) && !(x2 > lo && x2 < hi))
      x2 = 0.5 * (lo + hi); // the secant left the bracket: bisect
    x0 = x1;
    r0 = r1;
    x1 = x2;
  }
}

bool FeatheringHinge::start(Real t_s) {
  t_ = t0_ = t_s;
  n_ = 0;
  failure_.clear();
  last_iterations_ = 0;
  const Jet rigid = rigid_eta_->eval(t_s);
  for (int i = 0; i < 2; ++i) {
    PerWing &w = wing_[i];
    const Side side = static_cast<Side>(i);
    // eta, eta' from the rigid program, eta'' from the balance with the aerodynamics
    if (!solve(w, side, t_s, true, Jet{rigid.v, rigid.d1, rigid.d2}, 0.0))
      return false;
    if (i == 0) {
      // J_am: the added-mass pitch inertia, -d(a . M_a)/d eta'' (linear in eta''), here
      const Real a_ma0 = aero_torque_Nm(side);
      const Jet j = w.eta;
      w.eta_program->set(Jet{j.v, j.d1, j.d2 + 1.0});
      w.motion->state(t_s, side, w.ws);
      w.bem->evaluate(w.ws, w.ld);
      j_am_ = std::max(0.0, a_ma0 - (w.ws.hand * w.ws.e_s).dot(w.ld.m_aero_hinge));
      (void)residual(w, side, t_s, j, true); // back to the solved state and its loads
      aero_evaluations_ += 2;
    }
    if (!loads_finite(w.ld)) {
      failure_ = "non-finite loads at the start";
      return false;
    }
  }
  return true;
}

bool FeatheringHinge::step() {
  const Real t1 = t0_ + static_cast<Real>(n_ + 1) * dt_;
  const bool tight = opt_.coupling == HingeOptions::Coupling::kTight;
  last_iterations_ = 0;
  for (int i = 0; i < 2; ++i) {
    PerWing &w = wing_[i];
    const Side side = static_cast<Side>(i);
    w.m_aero_fixed = w.ld.m_aero_hinge; // loose: the moment of the state at t_n
    w.eta_d2_fixed = w.eta.d2;
    const Jet prev = w.eta;
    if (!solve(w, side, t1, tight, prev, dt_))
      return false;
    if (!tight) { // the loads of the new state (recorded, and held over the next step)
      w.bem->evaluate(w.ws, w.ld);
      ++aero_evaluations_;
    }
    if (!loads_finite(w.ld) || !std::isfinite(w.eta.v)) {
      failure_ = "non-finite loads at t = " + std::to_string(t1) + " s";
      return false;
    }
    if (std::abs(w.eta.v - opt_.rest_angle_rad) > kPi) {
      failure_ =
          "the wing turned over about its hinge at t = " + std::to_string(t1) +
          " s (eta - eta_rest = " + std::to_string((w.eta.v - opt_.rest_angle_rad) * kRadToDeg) +
          " deg): the hinge is too soft for this load (stiffen it, add damping, or use the "
          "tight coupling)";
      return false;
    }
  }
  t_ = t1;
  ++n_;
  return true;
}

Real FeatheringHinge::spring_torque_Nm(Side s) const {
  const Jet &j = wing_[idx(s)].eta;
  return -opt_.stiffness_Nm_per_rad * (j.v - opt_.rest_angle_rad) - opt_.damping_Nms_per_rad * j.d1;
}

Real FeatheringHinge::elastic_energy_J(Side s) const {
  const Real d = wing_[idx(s)].eta.v - opt_.rest_angle_rad;
  return 0.5 * opt_.stiffness_Nm_per_rad * d * d;
}

Real FeatheringHinge::aero_torque_Nm(Side s) const {
  const PerWing &w = wing_[idx(s)];
  return (w.ws.hand * w.ws.e_s).dot(w.ld.m_aero_hinge);
}

Real FeatheringHinge::motor_torque_Nm(Side s) const {
  const PerWing &w = wing_[idx(s)];
  const Vec3 a = w.ws.hand * w.ws.e_s;
  return (w.m_joint - a.dot(w.m_joint) * a).norm();
}

} // namespace wb
