#pragma once
// Free flight of a rigid body with two flapping wings: Newton-Euler equations of the body and
// the wings' mass moving relative to it (seed 001 appendix A, eqs. A1-A2), quasi-steady
// aerodynamic forces (aero/blade_element) and gravity, integrated in time.
//
// Unknowns are the body's centre-of-mass acceleration a and angular acceleration alpha (both
// in the global frame G). With r_i the vector from the body's centre of mass to wing i's,
// a_i0 the acceleration of that point and alpha_i0 the wing's angular acceleration when a and
// alpha are zero (the prescribed flapping and the body's rates; kinematics/wing_motion), the
// wing's centre of mass accelerates at a + alpha x r_i + a_i0 and the wing turns at
// alpha + alpha_i0. Linear momentum (A1) and angular momentum about the body's centre of mass
// (A2, d'Alembert: inertial and external moments balance about any point) give
//   M a - sum m_w [r_i]x alpha                        = F_aero + M g - sum m_w a_i0
//   sum m_w [r_i]x a + (I_b + sum (I_wi - m_w [r_i]x[r_i]x)) alpha
//        = sum (M_aero,hinge_i + h_i x F_aero_i + r_i x m_w g) - omega x I_b omega
//          - sum (r_i x m_w a_i0 + I_wi alpha_i0 + omega_wi x I_wi omega_wi)
// with M = m_b + 2 m_w, I_b the body's inertia about its centre of mass and I_wi each wing's
// about its own centre of mass (both in G), h_i the hinge position from the body's centre of
// mass. This is A1-A2 written in G, the single- and double-underlined terms included (the
// wing's motion relative to the body). The longitudinal model keeps a_x, a_z and alpha_y and
// the x, z force and y moment equations (the other three are the constraint of plane motion).
//
// The aerodynamic forces use the instantaneous body velocity and rate in the wings' velocity;
// the body's own acceleration is left out of the wings' added-mass reaction (the wings'
// added mass is about 1 % of the body's mass for the hawkmoth and the fruit fly, docs/FLIGHT.md).
//
// Integration: classic fourth-order Runge-Kutta with a fixed step that divides the wingbeat
// (resolving the wingbeat: 100 to 400 steps per cycle); the orientation is a unit quaternion,
// renormalised after every step.
#include "aero/blade_element.hpp"
#include "model/wing.hpp"

#include <Eigen/Geometry>
#include <functional>
#include <vector>

namespace wb {

// Mass properties of the insect as a free body.
struct FlightMassProperties {
  Real body_mass_kg = 0;                  // m_b: the body without its wings [kg]
  Mat3 body_inertia_kg_m2 = Mat3::Zero(); // I_b about the body's centre of mass, body axes [kg m^2]
  Real wing_mass_kg = 0;                  // m_w, each wing [kg]
  Vec3 wing_com_local_m = Vec3::Zero();   // wing centre of mass from the hinge, (e_c, e_s, e_n) [m]
  Mat3 wing_inertia_com_local_kg_m2 = Mat3::Zero(); // about the wing's centre of mass [kg m^2]
  Real total_mass_kg() const { return body_mass_kg + 2 * wing_mass_kg; }
};

// Body inertias not given by a preset: I_xx and I_zz of a uniform solid cylinder of length L
// whose I_yy is the given one, I_yy = m (3 r^2 + L^2) / 12, I_xx = m r^2 / 2, I_zz = I_yy (radius
// r from I_yy; r = L / 10 when the given I_yy is below a thin rod's). Body axes x forward,
// y left, z dorsal.
Mat3 body_inertia_from_pitch(Real mass_kg, Real length_m, Real Iyy_kg_m2);

// From the morphology: the body mass is the total less both wings (model/wing.hpp: Body::mass_kg
// includes the wings), the wing's inertia moved from the hinge to its centre of mass.
FlightMassProperties mass_properties(const Insect &insect, const Mat3 &body_inertia_kg_m2);

// State of the free body, global frame G (x forward, y left, z up).
struct FlightState {
  Vec3 position_m = Vec3::Zero();                               // centre of mass [m]
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity(); // body -> G
  Vec3 velocity_m_s = Vec3::Zero();                             // centre-of-mass velocity [m/s]
  Vec3 omega_body_rad_s = Vec3::Zero(); // angular velocity, body axes [rad/s]
  Mat3 R_GB() const { return attitude.toRotationMatrix(); }
  // nose-up pitch angle of the body axis above the horizontal [rad] (plane motion)
  Real pitch_rad() const;
};
// the state with the body pitched nose up by chi about -y (G's y is to the left)
FlightState pitched_state(Real chi_rad, const Vec3 &velocity_m_s = Vec3::Zero(),
                          Real pitch_rate_rad_s = 0);

// Rates of the state and what the right-hand side saw (one evaluation).
struct FlightRates {
  Vec3 acceleration_m_s2 = Vec3::Zero();           // a, G
  Vec3 angular_acceleration_rad_s2 = Vec3::Zero(); // alpha, G
  Vec3 aero_force_N = Vec3::Zero();                // both wings, G
  Vec3 aero_moment_cg_Nm = Vec3::Zero();           // both wings, about the body's centre of mass, G
  Real aero_power_W = 0;                           // both wings
  bool finite = true;
};

struct FlightOptions {
  bool longitudinal = true; // plane motion (x, z, pitch); false: six degrees of freedom
  bool aerodynamics = true; // false: gravity and inertia only (tests, energy checks)
  Real gravity_m_s2 = kGravity_m_s2;
  Vec3 wind_m_s = Vec3::Zero(); // uniform, steady free stream [m/s]
};

// The equations of motion: allocation-free after construction.
class FreeFlightModel {
public:
  FreeFlightModel(const Wing &wing, const WingMotion &motion, AeroOptions aero,
                  FlightMassProperties mass, FlightOptions options);
  // accelerations at time t [s] and state x (both wings' aerodynamics evaluated)
  FlightRates rates(Real t_s, const FlightState &x);
  // one classic RK4 step of dt [s]
  FlightState step(Real t_s, const FlightState &x, Real dt_s);
  // total linear momentum [kg m/s] and angular momentum about the global origin [kg m^2/s] of
  // body and wings, and their kinetic energy [J] (checks of the equations)
  void momentum(Real t_s, const FlightState &x, Vec3 &linear, Vec3 &angular, Real &kinetic_J) const;
  // centre of mass of body and wings [m], G
  Vec3 centre_of_mass(Real t_s, const FlightState &x) const;
  const FlightMassProperties &mass() const { return mass_; }
  const FlightOptions &options() const { return opt_; }
  const WingMotion &motion() const { return motion_; }
  const AeroOptions &aero_options() const { return aero_.options(); }

private:
  struct Derivative {
    Vec3 dp, dv, dw_body;
    Eigen::Vector4d dq;
  };
  Derivative derivative(Real t, const FlightState &x, FlightRates *out);
  BodyPose pose(const FlightState &x) const;
  void wing_frame(const WingState &ws, Vec3 &com_offset_G, Mat3 &inertia_G) const;
  // wing i's state at t and pose P, its centre of mass from the hinge and inertia, G
  void wing_mass(Real t, int i, const BodyPose &P, WingState &ws, Vec3 &com_offset_G,
                 Mat3 &inertia_G) const;

  WingMotion motion_;
  BladeElementModel aero_;
  FlightMassProperties mass_;
  FlightOptions opt_;
  WingState ws_[2];
  WingLoads ld_[2];
};

// A record of a free flight: one row per step.
struct FlightTrajectory {
  std::vector<Real> t_s;
  std::vector<FlightState> states;
  std::vector<FlightRates> rates; // at each recorded state
};

// Integrates cycles x steps_per_cycle RK4 steps from x0 at t0. `progress` (fraction done) is
// called once per cycle and returns false to stop. The run stops early (and says why in
// `reason`) when the state stops being finite or the body turns over (its axis more than 90 deg
// from its initial direction).
struct FreeFlightResult {
  FlightTrajectory trajectory;
  bool ok = true;           // false: the state stopped being finite, or the body turned over
  bool turned_over = false; // the body axis passed 90 deg from its initial direction
  bool stopped = false;
  std::string reason;
};
FreeFlightResult integrate_free_flight(FreeFlightModel &model, const FlightState &x0, Real t0_s,
                                       Real frequency_hz, int cycles, int steps_per_cycle,
                                       const std::function<bool(double)> &progress = {});

// A release state on the flapping cycle: the body's velocity, rates and attitude oscillate
// within each wingbeat, so releasing it with the cycle-mean values at t0 starts it off the
// periodic motion (a perturbation of the size of the within-cycle oscillation). This shoots
// for the initial state whose first-cycle means of velocity, body rates and attitude are
// those of `target` (fixed-point iterations of one cycle each; the residual, in m/s, rad/s
// and rad, of the returned state, measured over one more cycle, is returned in `mismatch`).
struct ReleaseMismatch {
  Real velocity_m_s = 0, rate_rad_s = 0, attitude_rad = 0; // first-cycle mean - target
};
FlightState cycle_mean_release(FreeFlightModel &model, const FlightState &target, Real t0_s,
                               Real frequency_hz, int steps_per_cycle, int iterations,
                               ReleaseMismatch *mismatch = nullptr);

} // namespace wb
