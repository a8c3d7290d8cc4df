#pragma once
// Passive feathering on a torsional wing hinge, coupled to the quasi-steady blade-element
// model: seed 000 §II C-D, eqs. 2-15 (Xue et al., hawkmoth forward flight).
//
// The stroke phi(t) and deviation theta(t) are prescribed; the feathering angle eta is free and
// follows the wing's rotational dynamics about its hinge. Newton-Euler about the hinge, three
// axes, global frame (the body is locked: it moves at constant velocity and pitch rate):
//   I alpha + omega x I omega + m_w d_cm x a_h  =  M_a + M_g + M_p + M_j                    (1)
// I the wing's inertia about the hinge, d_cm = R_wg its centre of mass from the hinge, a_h the
// hinge acceleration, M_a the aerodynamic moment about the hinge (aero/blade_element.hpp),
// M_g = d_cm x m_w g gravity, M_p = d_cm x F_p the impulse disturbance (seed 000 eqs. 13-14
// taken about the hinge) and M_j the joint torque from the thorax (seed 000's M_b2w + M_k).
//
// Seed 000 eq. 3 writes the same balance about the body's centre of mass in the body frame.
// Its R_h terms (the first term of B_2w, C_w, and the R_h parts of a_2 and c) are the moment
// of the hinge reaction force about the centre of mass, R_h x (m_w a_cm - F_a - m_w g). With the
// body locked these terms appear on both sides and cancel. E_w2b I_w E_b2w is I in body axes.
// b_2 holds the gyroscopic and frame-rate terms; here that is omega x I omega, because I is
// rotated into the global frame at every instant. a_2 is the gravity moment. Every term of
// eqs. 3-9 is kept except the body's own motion, which stays locked, as in seed 000 §II D.
//
// Eqs. 10-11 (Euler-angle rates and omega): alpha = alpha_0 + a_eta eta'', where alpha_0 is
// the angular acceleration with eta'' = 0 (kinematics/wing_motion.hpp builds it from the
// Euler chain) and a_eta = hand e_s is the feathering joint axis. The joint is passive about
// a_eta. The thorax supplies any torque about the other two axes (those of the prescribed phi
// and theta), but about a_eta only the spring and damper act:
//   a_eta . M_j = T_eta = -k_eta (eta - eta_rest) - c_eta eta'           (seed 000 eq. 2)
// Projecting (1) on a_eta gives the scalar equation of motion, J = a_eta . I a_eta:
//   J eta'' = a_eta . (M_a + M_g + M_p - I alpha_0 - omega x I omega - m_w d_cm x a_h) + T_eta
// The other two components of (1) give M_j, the flight motor's torque.
//
// The added-mass part of M_a depends on eta'' as well:
//  - loose coupling (seed 000 §II B) takes M_a from the state at the start of the step and
//    holds it over the step, except for its added-mass part along a_eta, -J_am eta'', which
//    is taken at the new eta'' (J_am, the added-mass pitch inertia, is measured once at the
//    start by a finite difference of the blade-element moment). An explicit added mass would
//    multiply the error by -J_am / J every step: unstable for a light wing whose added-mass
//    pitch inertia exceeds its own, at any step size (the added-mass instability of
//    partitioned fluid-structure coupling; Causin, Gerbeau & Nobile 2005, CMAME 194:4506);
//  - tight coupling re-evaluates M_a at every iterate of the step until the balance at the new
//    time holds.
// Time stepping: Newmark average acceleration (the trapezoidal rule, 2nd order, unconditionally
// stable for the linear spring; Newmark 1959, ASCE J. Eng. Mech. 85:67) on (eta, eta'). The
// nonlinear balance at t_{n+1} is solved for eta''_{n+1} by the secant method, safeguarded by
// bisection once a sign change brackets the root (the quasi-steady moment jumps where the
// chordwise stream changes sign); t_n = t_0 + n dt from an integer step count.
#include "aero/blade_element.hpp"
#include "kinematics/wing_motion.hpp"
#include "model/wing.hpp"

#include <memory>
#include <string>

namespace wb {

class SettableAngle; // feathering_hinge.cpp

struct HingeOptions {
  Real stiffness_Nm_per_rad = 0; // k_eta, seed 000 eq. 2 [N m / rad]
  Real damping_Nms_per_rad = 0;  // c_eta (seed 000 has none) [N m s / rad]
  Real rest_angle_rad = kPi / 2; // eta_rest, canonical angle: chord normal to the stroke plane
  enum class Coupling { kLoose, kTight };
  Coupling coupling = Coupling::kLoose;
  bool gravity = true;              // M_g in (1)
  Real iteration_tolerance = 1e-10; // relative change of eta'' that ends a step's iteration
  int max_iterations = 100;         // balance evaluations per wing and step
};

// A force on each wing's centre of mass (seed 000 eqs. 13-15), global frame, on for
// start_s <= t < start_s + duration_s.
struct ImpulseDisturbance {
  Vec3 force_N = Vec3::Zero();
  Real start_s = 0;
  Real duration_s = 0;
  bool active(Real t_s) const {
    return duration_s > 0 && t_s >= start_s && t_s < start_s + duration_s;
  }
};

class FeatheringHinge {
public:
  // prescribed.eta is the rigid feathering program: it gives the initial state (start()) and
  // the reference eta reports compare with. dt_s is the fixed time step, frequency_hz scales
  // the iteration tolerance.
  FeatheringHinge(const Wing &wing, const WingAngles &prescribed, const BodyMotion &body,
                  const Vec3 &hinge_right_m, const AeroOptions &aero, const HingeOptions &hinge,
                  Real frequency_hz, Real dt_s);

  // eta and eta' of both wings from the rigid program at t_s, eta'' from the balance (1).
  // false (see failure()) when the balance cannot be solved.
  bool start(Real t_s);
  // advance both wings by one step; false when a wing's balance did not converge or a value is
  // not finite (failure() says which, where and when)
  bool step();
  void set_disturbance(const ImpulseDisturbance &d) { disturbance_ = d; }

  Real time_s() const { return t_; }
  // state and loads of a wing at time_s() (the loads' inertia includes no gravity)
  const WingState &state(Side s) const { return wing_[idx(s)].ws; }
  const WingLoads &loads(Side s) const { return wing_[idx(s)].ld; }
  Jet eta(Side s) const { return wing_[idx(s)].eta; }
  Jet rigid_eta(Real t_s) const { return rigid_eta_->eval(t_s); }
  Real spring_torque_Nm(Side s) const; // T_eta, spring and damper [N m]
  Real elastic_energy_J(Side s) const; // 1/2 k_eta (eta - eta_rest)^2 [J]
  Real aero_torque_Nm(Side s) const;   // a_eta . M_a about the feathering axis [N m]
  Real added_mass_inertia_kg_m2() const { return j_am_; } // J_am, measured at start()
  Real motor_torque_Nm(Side s) const; // |M_j - T_eta a_eta|, the thorax's torque [N m]
  int last_iterations() const { return last_iterations_; } // balance evaluations, both wings
  long long aero_evaluations() const { return aero_evaluations_; }
  const std::string &failure() const { return failure_; }
  const HingeOptions &options() const { return opt_; }

private:
  struct PerWing {
    std::shared_ptr<SettableAngle> eta_program;
    std::unique_ptr<WingMotion> motion;
    std::unique_ptr<BladeElementModel> bem;
    WingState ws;
    WingLoads ld;
    Jet eta;
    Vec3 m_aero_fixed = Vec3::Zero(); // loose coupling: M_a held over the step
    Real eta_d2_fixed = 0;            // eta'' of the state M_a was taken at
    Vec3 m_joint = Vec3::Zero();      // M_j at the current state
    Real J = 0;                       // a_eta . I a_eta at the current state
  };
  static std::size_t idx(Side s) { return s == Side::kRight ? 0 : 1; }
  // residual of the projected balance (1) at time t for eta = j; evaluates the aerodynamics
  // when with_aero (tight coupling, start), otherwise uses m_aero_fixed
  Real residual(PerWing &w, Side side, Real t, const Jet &j, bool with_aero);
  bool solve(PerWing &w, Side side, Real t, bool with_aero, const Jet &previous, Real dt);

  HingeOptions opt_;
  AngleProgramPtr rigid_eta_;
  Real mass_kg_ = 0;
  Vec3 com_local_m_ = Vec3::Zero();
  Mat3 inertia_local_ = Mat3::Zero();
  Real acc_scale_ = 1; // (2 pi f)^2 [rad/s^2]
  Real dt_ = 0, t_ = 0, t0_ = 0;
  long long n_ = 0; // steps since start(): t = t0 + n dt
  Real j_am_ = 0;   // added-mass pitch inertia about the feathering axis [kg m^2]
  ImpulseDisturbance disturbance_;
  PerWing wing_[2];
  int last_iterations_ = 0;
  long long aero_evaluations_ = 0;
  std::string failure_;
};

} // namespace wb
