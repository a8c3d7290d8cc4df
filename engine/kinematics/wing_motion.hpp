#pragma once
// Pose, angular velocity and angular acceleration of both wings, and velocity and
// acceleration of any wing point, for prescribed Euler-angle programs, body motion and a
// free stream. Conventions: kinematics/conventions.hpp (canonical wingbeat angles).
//
// Frames: G global (x forward, y left, z up); B body, R_GB = Ry(-chi(t)), chi nose-up body
// angle with chi(t) = chi0 + q t; S stroke plane, body-fixed, R_BS = Ry(beta_b);
// W wing, R_SW = Rz(phi) Rx(-theta) Ry(-eta) (right wing), mirrored for the left wing.
// Angular velocity of the Euler chain (joint axes a_i, rates qdot_i; Craig, Introduction to
// Robotics, ch. 5):  omega = sum a_i qdot_i,  alpha = sum (a_i qddot_i + omega_{i-1} x a_i qdot_i).
#include "kinematics/angle_program.hpp"

namespace wb {

enum class Side { kRight = 0, kLeft = 1 };
enum class Frame { kGlobal, kBody, kStrokePlane, kWing };

struct WingAngles {
  AngleProgramPtr phi, theta, eta; // canonical angles (rad) as functions of time
};

struct BodyMotion {
  Real body_angle_rad = 0;          // chi0, nose up from horizontal
  Real pitch_rate_rad_s = 0;        // q, nose-up pitch rate (constant)
  Real stroke_plane_body_rad = 0;   // beta_b, stroke-plane angle relative to the body axis
  Vec3 velocity_m_s = Vec3::Zero(); // body (centre of mass) velocity in G, constant
  Vec3 wind_m_s = Vec3::Zero();     // free-stream air velocity in G, uniform and steady
};

// The body's instantaneous pose and rates, for free flight (flight/rigid_body): the wings'
// motion relative to the body is the prescribed one, the body's comes from the integrator.
// Body accelerations are not part of it: the wing state is the one with the body's linear and
// angular acceleration zero (the flight equations carry those terms themselves).
struct BodyPose {
  Mat3 R_GB = Mat3::Identity();     // body -> global rotation
  Vec3 position_m = Vec3::Zero();   // centre of mass in G [m]
  Vec3 velocity_m_s = Vec3::Zero(); // centre-of-mass velocity in G [m/s]
  Vec3 omega_rad_s = Vec3::Zero();  // body angular velocity in G [rad/s]
  Vec3 wind_m_s = Vec3::Zero();     // free-stream air velocity in G [m/s]
};

// Everything about one wing at one instant, in the global frame unless named otherwise.
struct WingState {
  Real t_s = 0;
  Side side = Side::kRight;
  Real hand = 1;         // +1 right wing, -1 left: e_n = hand * e_s x e_c is dorsal
  Jet phi, theta, eta;   // canonical angles [rad, rad/s, rad/s^2]
  Mat3 R_GB, R_GS, R_GW; // rotations body/stroke/wing -> global
  Vec3 e_c, e_s, e_n;    // chord (to leading edge), span (root to tip), dorsal normal
  Vec3 omega, alpha;     // wing angular velocity [rad/s] and acceleration [rad/s^2] in G
  Vec3 omega_body;       // body angular velocity in G [rad/s]
  Vec3 omega_flap;       // omega - omega_body: flapping relative to the body [rad/s]
  Vec3 omega_S, alpha_S; // flapping angular velocity/acceleration in the stroke frame
  Vec3 hinge_pos, hinge_vel, hinge_acc; // hinge position [m], velocity [m/s], accel. [m/s^2]
  Vec3 body_pos;                        // body centre of mass [m]
  Vec3 wind;                            // free-stream air velocity [m/s]

  // point at span r [m] and chordwise xi [m] (towards the leading edge from the axis)
  Vec3 point_offset(Real r, Real xi) const { return r * e_s + xi * e_c; }
  Vec3 point_velocity(Real r, Real xi) const {
    return hinge_vel + omega.cross(point_offset(r, xi));
  }
  Vec3 point_acceleration(Real r, Real xi) const {
    const Vec3 d = point_offset(r, xi);
    return hinge_acc + alpha.cross(d) + omega.cross(omega.cross(d));
  }
  // a global vector expressed in another frame
  Vec3 to_frame(Frame f, const Vec3 &v_global) const;
};

class WingMotion {
public:
  WingMotion(WingAngles angles, BodyMotion body, Vec3 hinge_right_body_m);
  // fills `out` (no allocation); t in s
  void state(Real t_s, Side side, WingState &out) const;
  // the same with the body at `pose` instead of the prescribed BodyMotion (free flight)
  void state(Real t_s, Side side, const BodyPose &pose, WingState &out) const;
  // the pose the prescribed BodyMotion gives at t
  BodyPose prescribed_pose(Real t_s) const;
  Real stroke_plane_body_rad() const { return body_.stroke_plane_body_rad; }
  const BodyMotion &body() const { return body_; }

private:
  WingAngles angles_;
  BodyMotion body_;
  Vec3 hinge_right_;
};

} // namespace wb
