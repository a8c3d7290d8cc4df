#pragma once
// Cycle-averaged aerodynamic loads of the insect held in a given flight state: the body moves
// at constant velocity (u, v, w) and rotates at constant rates (p, q, r) with its attitude
// frozen over the wingbeat, while the wings flap as prescribed. This is the averaged model of
// the stability analyses of flapping flight (Taylor & Thomas 2003, J. Exp. Biol. 206:4233;
// Sun & Xiong 2005, J. Exp. Biol. 208:447; seed 001 eqs. 2.4-2.6 take the same cycle averages
// of the free-flight accelerations, seed 003 Figs. 9-10 measure them on a robotic flapper).
// Over a periodic wingbeat the wings' inertial force and moment average to zero (they are
// time derivatives of periodic momenta), so the averaged loads are aerodynamic and gravity.
//
// Body axes here are the flight-dynamics ones: x forward along the body, y to the right, z
// down (ventral); u, v, w [m/s] and p, q, r [rad/s] (q > 0 nose up); forces X, Y, Z [N] and
// moments L, M, N [N m] about the body's centre of mass. The engine's body frame B (x forward,
// y left, z dorsal; kinematics/wing_motion.hpp) is these axes turned half a turn about x.
//
// Kinematic controls (seed 001 §2.1: amplitude Z, stroke-plane angle beta, offset zeta_phi;
// the body angle and the feathering offset for forward flight, seed 000 Table I):
//   stroke amplitude  phi(t) = phi_mean + (Z / Z0) (phi0(t) - phi_mean0) + (zeta_phi - ...)
//                     i.e. the prescribed program scaled about its mean to half-range Z,
//   stroke offset     zeta_phi, the cycle-mean stroke angle,
//   stroke plane      beta, the stroke plane's angle to the body axis (kinematics conventions),
//   body angle        chi, nose-up angle of the body axis above the horizontal,
//   rotation offset   added to the feathering angle eta.
#include "flight/rigid_body.hpp"

#include <array>
#include <string>

namespace wb {

enum class Control { kStrokeAmplitude, kStrokeOffset, kStrokePlane, kBodyAngle, kRotationOffset };
inline constexpr int kControlCount = 5;
std::string to_string(Control c); // "stroke_amplitude", ...
bool parse_control(const std::string &name, Control &out);

// values of all five controls [rad]
using ControlValues = std::array<Real, kControlCount>;

// Flight-dynamics body-axis velocities and rates (see the header comment).
struct BodyRates {
  Real u = 0, v = 0, w = 0; // [m/s]
  Real p = 0, q = 0, r = 0; // [rad/s]
};

struct AveragedLoads {
  Real X = 0, Y = 0, Z = 0; // body-axis force [N]
  Real L = 0, M = 0, N = 0; // body-axis moment about the centre of mass [N m]
  Vec3 force_G_N = Vec3::Zero();
  Vec3 moment_cg_G_Nm = Vec3::Zero();
  Real aero_power_W = 0; // both wings, cycle mean
  // the wings' weight: their cycle-mean first moment of mass about the body's centre of mass,
  // sum m_w mean(r_i), flight-dynamics body axes [kg m], and the nose-up moment of their
  // weight at this attitude [N m] (it does not average out: the wings' mean centre of mass is
  // not the body's; seed 001 eq. A2's r_wg x m_w g)
  Vec3 wing_first_moment_kg_m = Vec3::Zero();
  Real M_gravity = 0;
  bool finite = true;
};

// Moments of the wings' weight about the body's centre of mass [N m], flight-dynamics body
// axes, for their first moment S (AveragedLoads::wing_first_moment_kg_m) at pitch theta and
// roll phi: g_b = g (-sin theta, cos theta sin phi, cos theta cos phi), M = S x g_b.
Vec3 wing_weight_moment(const Vec3 &S_kg_m, Real theta_rad, Real phi_rad, Real g_m_s2);

// What the averaged model needs of the insect.
struct FlightSetup {
  Wing wing;
  WingAngles angles; // the prescribed programs (controls modify them)
  BodyMotion body;   // body angle, stroke-plane angle, velocity (G) and wind
  Vec3 hinge_right_m = Vec3::Zero();
  AeroOptions aero;
  FlightMassProperties mass;
  Real frequency_hz = 0;
  Real gravity_m_s2 = kGravity_m_s2;
  Real weight_N() const { return mass.total_mass_kg() * gravity_m_s2; }
};

class CycleAverager {
public:
  // steps_per_cycle samples of the periodic loads (the rectangle rule, spectrally accurate
  // for smooth periodic integrands)
  CycleAverager(const FlightSetup &setup, int steps_per_cycle);
  // the controls as the setup prescribes them
  const ControlValues &base_controls() const { return base_; }
  // the wing motion with controls `c` (body motion as given); `eta` replaces the feathering
  // program when given (seed 003's psi_add modulation)
  WingMotion motion(const ControlValues &c, const BodyMotion &body,
                    const AngleProgramPtr &eta = nullptr) const;
  // averaged loads at controls c, flight velocity V_G (the centre of mass's, global frame) and
  // body rates (p, q, r); u, v, w follow from V_G - wind and the attitude
  AveragedLoads evaluate(const ControlValues &c, const BodyRates &rates_body);
  // the same with the feathering program replaced by `eta`
  AveragedLoads evaluate(const ControlValues &c, const BodyRates &rates_body,
                         const AngleProgramPtr &eta);
  // body-axis velocities of the reference flight (the setup's body velocity less wind) at
  // body angle chi
  BodyRates reference_rates(Real body_angle_rad) const;
  const FlightSetup &setup() const { return setup_; }
  int steps_per_cycle() const { return steps_; }
  // blade-element evaluations so far (blades x wings x samples per average)
  long long element_evaluations() const { return evaluations_; }

private:
  FlightSetup setup_;
  int steps_;
  BladeElementModel aero_;
  ControlValues base_{};
  Real phi_mean0_ = 0, phi_half_range0_ = 0;
  WingState ws_;
  WingLoads ld_;
  long long evaluations_ = 0;
};

} // namespace wb
