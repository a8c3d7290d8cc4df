#include "kinematics/wing_motion.hpp"

#include "core/rotation.hpp"

namespace wb {

Vec3 WingState::to_frame(Frame f, const Vec3 &v) const {
  switch (f) {
  case Frame::kGlobal:
    return v;
  case Frame::kBody:
    return R_GB.transpose() * v;
  case Frame::kStrokePlane:
    return R_GS.transpose() * v;
  case Frame::kWing:
    return R_GW.transpose() * v;
  }
  return v;
}

WingMotion::WingMotion(WingAngles angles, BodyMotion body, Vec3 hinge_right_body_m)
    : angles_(std::move(angles)), body_(std::move(body)), hinge_right_(hinge_right_body_m) {}

BodyPose WingMotion::prescribed_pose(Real t) const {
  BodyPose p;
  const Real chi = body_.body_angle_rad + body_.pitch_rate_rad_s * t;
  p.R_GB = rot_y(-chi);
  p.position_m = body_.velocity_m_s * t;
  p.velocity_m_s = body_.velocity_m_s;
  p.omega_rad_s = Vec3(0, -body_.pitch_rate_rad_s, 0); // nose up is about -y (y is left)
  p.wind_m_s = body_.wind_m_s;
  return p;
}

void WingMotion::state(Real t, Side side, WingState &s) const {
  state(t, side, prescribed_pose(t), s);
}

void WingMotion::state(Real t, Side side, const BodyPose &pose, WingState &s) const {
  s.t_s = t;
  s.side = side;
  s.hand = side == Side::kRight ? 1.0 : -1.0;
  s.phi = angles_.phi->eval(t);
  s.theta = angles_.theta->eval(t);
  s.eta = angles_.eta->eval(t);

  // right-wing Euler chain in the stroke frame: Rz(phi) Rx(-theta) Ry(-eta)
  const Mat3 Rz = rot_z(s.phi.v), Rx = rot_x(-s.theta.v), Ry = rot_y(-s.eta.v);
  const Mat3 Rzx = Rz * Rx;
  Mat3 R_SW = Rzx * Ry;
  const Vec3 a1 = Vec3::UnitZ(), a2 = Rz.col(0), a3 = Rzx.col(1);
  const Real q1 = s.phi.d1, q2 = -s.theta.d1, q3 = -s.eta.d1;
  const Vec3 w1 = a1 * q1, w2 = w1 + a2 * q2;
  Vec3 wS = w2 + a3 * q3;
  Vec3 aS =
      a1 * s.phi.d2 + a2 * (-s.theta.d2) + a3 * (-s.eta.d2) + w1.cross(a2 * q2) + w2.cross(a3 * q3);
  Vec3 ec = R_SW.col(0), es = -R_SW.col(1);
  Vec3 hinge = hinge_right_;
  if (side == Side::kLeft) {
    // mirror in the x-z plane: vectors v -> M v, pseudovectors w -> -M w
    const Eigen::DiagonalMatrix<Real, 3> M(1, -1, 1);
    R_SW = M * R_SW * M;
    wS = -(M * wS);
    aS = -(M * aS);
    ec = M * ec;
    es = M * es;
    hinge = M * hinge;
  }
  s.omega_S = wS;
  s.alpha_S = aS;

  s.R_GB = pose.R_GB;
  s.R_GS = s.R_GB * rot_y(body_.stroke_plane_body_rad);
  s.R_GW = s.R_GS * R_SW;
  s.e_c = s.R_GS * ec;
  s.e_s = s.R_GS * es;
  s.e_n = s.hand * s.e_s.cross(s.e_c);

  s.omega_body = pose.omega_rad_s;
  const Vec3 wflapG = s.R_GS * wS;
  s.omega_flap = wflapG;
  s.omega = s.omega_body + wflapG;
  s.alpha = s.R_GS * aS + s.omega_body.cross(wflapG); // body angular acceleration excluded

  s.body_pos = pose.position_m;
  s.wind = pose.wind_m_s;
  const Vec3 h = s.R_GB * hinge;
  s.hinge_pos = s.body_pos + h;
  s.hinge_vel = pose.velocity_m_s + s.omega_body.cross(h);
  s.hinge_acc = s.omega_body.cross(s.omega_body.cross(h));
}

} // namespace wb
