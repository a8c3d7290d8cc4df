// WingMotion / WingState: wing axes and their sign conventions, left/right mirror symmetry,
// angular velocity and acceleration against finite differences of R_GW, point kinematics
// against finite differences of the point position, stroke-plane tilt and frame changes.
#include "kinematics/wing_motion.hpp"
#include "support/common.hpp"

#include "core/rotation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

namespace wb {
namespace {

using wbtest::kGolden;
const Eigen::DiagonalMatrix<Real, 3> kMirror(1, -1, 1);

AngleProgramPtr constant(Real v) { return std::make_shared<ConstantProgram>(v); }

WingState pose(Real phi, Real theta, Real eta, Side side, Real beta_b = 0, Real chi = 0) {
  BodyMotion body;
  body.body_angle_rad = chi;
  body.stroke_plane_body_rad = beta_b;
  const WingMotion m({constant(phi), constant(theta), constant(eta)}, body,
                     Vec3(0.001, -0.002, 0.0005));
  WingState s;
  m.state(0.0, side, s);
  return s;
}

void expect_vec_near(const Vec3 &a, const Vec3 &b, Real tol, const char *what) {
  EXPECT_LE((a - b).norm(), tol) << what << ": got [" << a.transpose() << "], expected ["
                                 << b.transpose() << "]";
}

// All three angles Fourier programs, tilted stroke plane, body angle, pitch rate and velocity.
struct Flapping {
  Real f = 25;
  WingMotion motion;
  Flapping()
      : motion({std::make_shared<FourierProgram>(25, 0.1, std::vector<Real>{1.0, 0.05, 0.02},
                                                 std::vector<Real>{0.1, -0.03, 0.01}, 0.05),
                std::make_shared<FourierProgram>(25, 0.05, std::vector<Real>{0.1, 0.02},
                                                 std::vector<Real>{0.15, 0.01}),
                std::make_shared<FourierProgram>(25, kPi / 2, std::vector<Real>{0.2, 0.05, 0.02},
                                                 std::vector<Real>{0.9, 0.1, 0.03}, 0.02)},
               make_body(), Vec3(0.0012, -0.0021, 0.0007)) {}
  static BodyMotion make_body() {
    BodyMotion b;
    b.body_angle_rad = 0.3;
    b.pitch_rate_rad_s = 2.0;
    b.stroke_plane_body_rad = 0.4;
    b.velocity_m_s = Vec3(1.5, 0.1, -0.2);
    b.wind_m_s = Vec3(-0.3, 0, 0.1);
    return b;
  }
  WingState at(Real t, Side side) const {
    WingState s;
    motion.state(t, side, s);
    return s;
  }
};

Vec3 vee(const Mat3 &W) { return Vec3(W(2, 1), W(0, 2), W(1, 0)); }

// ---------------------------------------------------------------- axes and sign conventions

TEST(WingState, AxesAreOrthonormalAndRightHanded) {
  const Flapping fl;
  for (Side side : {Side::kRight, Side::kLeft}) {
    for (int i = 0; i < 40; ++i) {
      const Real t = (static_cast<Real>(i) + kGolden) / (20 * fl.f);
      const WingState s = fl.at(t, side);
      EXPECT_NEAR(s.e_c.norm(), 1, 1e-12);
      EXPECT_NEAR(s.e_s.norm(), 1, 1e-12);
      EXPECT_NEAR(s.e_n.norm(), 1, 1e-12);
      EXPECT_NEAR(s.e_c.dot(s.e_s), 0, 1e-12);
      EXPECT_NEAR(s.e_c.dot(s.e_n), 0, 1e-12);
      EXPECT_NEAR(s.e_s.dot(s.e_n), 0, 1e-12);
      EXPECT_NEAR(s.e_n.dot(s.hand * s.e_s.cross(s.e_c)), 1, 1e-12);
      for (const Mat3 *R : {&s.R_GB, &s.R_GS, &s.R_GW}) {
        EXPECT_LE((R->transpose() * *R - Mat3::Identity()).norm(), 1e-12);
        EXPECT_NEAR(R->determinant(), 1, 1e-12);
      }
      // chord along the wing frame's x axis, span along -y (right) / +y (left)
      expect_vec_near(s.e_c, s.R_GW.col(0), 1e-12, "e_c = R_GW x");
      expect_vec_near(s.e_s, -s.hand * s.R_GW.col(1), 1e-12, "e_s = -+ R_GW y");
    }
  }
  EXPECT_EQ(fl.at(0, Side::kRight).hand, 1.0);
  EXPECT_EQ(fl.at(0, Side::kLeft).hand, -1.0);
}

TEST(WingState, RightWingAtZeroAngles) {
  const WingState s = pose(0, 0, 0, Side::kRight);
  expect_vec_near(s.e_c, Vec3(1, 0, 0), 1e-15, "e_c");
  expect_vec_near(s.e_s, Vec3(0, -1, 0), 1e-15, "e_s");
  expect_vec_near(s.e_n, Vec3(0, 0, 1), 1e-15, "e_n");
  EXPECT_LE((s.R_GW - Mat3::Identity()).norm(), 1e-15);
}

TEST(WingState, PositiveStrokeAngleMovesTipForward) {
  const Real a = 0.4;
  const WingState s = pose(a, 0, 0, Side::kRight);
  expect_vec_near(s.e_s, Vec3(std::sin(a), -std::cos(a), 0), 1e-14, "e_s");
  EXPECT_GT(s.e_s.x(), 0);
  expect_vec_near(s.e_n, Vec3(0, 0, 1), 1e-14, "e_n stays dorsal");
}

TEST(WingState, PositiveDeviationLiftsTip) {
  const Real a = 0.3;
  const WingState s = pose(0, a, 0, Side::kRight);
  expect_vec_near(s.e_s, Vec3(0, -std::cos(a), std::sin(a)), 1e-14, "e_s");
  EXPECT_GT(s.e_s.z(), 0);
  expect_vec_near(s.e_c, Vec3(1, 0, 0), 1e-14, "e_c unchanged");
}

TEST(WingState, PositiveFeatheringRaisesLeadingEdge) {
  const Real a = 0.5;
  const WingState s = pose(0, 0, a, Side::kRight);
  expect_vec_near(s.e_c, Vec3(std::cos(a), 0, std::sin(a)), 1e-14, "e_c");
  EXPECT_GT(s.e_c.z(), 0);
  expect_vec_near(s.e_s, Vec3(0, -1, 0), 1e-14, "e_s unchanged");
  expect_vec_near(s.e_n, Vec3(-std::sin(a), 0, std::cos(a)), 1e-14, "e_n tilts back");
  // 90 deg: chord normal to the stroke plane, leading edge up
  const WingState v = pose(0, 0, kPi / 2, Side::kRight);
  expect_vec_near(v.e_c, Vec3(0, 0, 1), 1e-14, "e_c at 90 deg");
}

TEST(WingState, LeftWingIsMirrorImage) {
  // the simple poses
  const WingState z = pose(0, 0, 0, Side::kLeft);
  expect_vec_near(z.e_c, Vec3(1, 0, 0), 1e-15, "left e_c");
  expect_vec_near(z.e_s, Vec3(0, 1, 0), 1e-15, "left e_s");
  expect_vec_near(z.e_n, Vec3(0, 0, 1), 1e-15, "left e_n dorsal");
  EXPECT_GT(pose(0.4, 0, 0, Side::kLeft).e_s.x(), 0); // forward for both wings
  EXPECT_GT(pose(0, 0.3, 0, Side::kLeft).e_s.z(), 0); // up for both wings
  EXPECT_GT(pose(0, 0, 0.5, Side::kLeft).e_c.z(), 0); // leading edge up for both wings

  // general flapping: vectors mirror (v -> M v), angular velocities are pseudovectors
  // (w -> -M w); the dorsal normal of the mirrored wing is the mirrored dorsal normal
  const Flapping fl;
  for (int i = 0; i < 30; ++i) {
    const Real t = (static_cast<Real>(i) + kGolden) / (15 * fl.f);
    const WingState r = fl.at(t, Side::kRight), l = fl.at(t, Side::kLeft);
    // the body pitches about y, so the mirror of the global frame is the mirror of the body
    expect_vec_near(l.e_c, kMirror * r.e_c, 1e-12, "e_c");
    expect_vec_near(l.e_s, kMirror * r.e_s, 1e-12, "e_s");
    expect_vec_near(l.e_n, kMirror * r.e_n, 1e-12, "e_n");
    expect_vec_near(l.omega, -(kMirror * r.omega), 1e-9, "omega");
    expect_vec_near(l.alpha, -(kMirror * r.alpha), 1e-6, "alpha");
    expect_vec_near(l.omega_S, -(kMirror * r.omega_S), 1e-9, "omega_S");
    expect_vec_near(l.hinge_pos, kMirror * r.hinge_pos + 2 * Vec3(0, r.body_pos.y(), 0), 1e-15,
                    "hinge_pos");
    expect_vec_near(l.point_velocity(0.01, 0.002) - l.hinge_vel,
                    kMirror * (r.point_velocity(0.01, 0.002) - r.hinge_vel), 1e-9,
                    "point velocity relative to the hinge");
    EXPECT_LE((l.R_GW - kMirror * r.R_GW * kMirror).norm(), 1e-12);
  }
}

// ---------------------------------------------------------------- angular velocity, acceleration

// omega from the skew part of Rdot R^T, Rdot by central differences (h = 1e-6 T: truncation
// ~ (h omega)^2 / 6 ~ 1e-11 and round-off ~ 1e-16 / (h omega) ~ 1e-10 relative);
// alpha by central differences of the analytic omega (checked first).
TEST(WingMotion, AngularVelocityAndAccelerationMatchFiniteDifferences) {
  const Flapping fl;
  const Real T = 1 / fl.f, h = 1e-6 * T;
  const Real w_scale = 2 * kPi * fl.f * 2.0; // ~ peak |omega| [rad/s]
  const Real a_scale = w_scale * 2 * kPi * fl.f * 2.0;
  for (Side side : {Side::kRight, Side::kLeft}) {
    for (int i = 0; i < 60; ++i) {
      const Real t = (static_cast<Real>(i) + kGolden) * T / 30 - 0.3 * T;
      const WingState s = fl.at(t, side), p = fl.at(t + h, side), m = fl.at(t - h, side);
      const Mat3 Rdot = (p.R_GW - m.R_GW) / (2 * h);
      const Mat3 W = Rdot * s.R_GW.transpose();
      EXPECT_LE((W + W.transpose()).norm(), 1e-6 * w_scale) << "Rdot R^T is skew";
      const Vec3 w_fd = vee(0.5 * (W - W.transpose()));
      expect_vec_near(s.omega, w_fd, 1e-7 * w_scale, "omega vs FD of R_GW");
      const Vec3 a_fd = (p.omega - m.omega) / (2 * h);
      expect_vec_near(s.alpha, a_fd, 1e-7 * a_scale, "alpha vs FD of omega");

      // the parts: body rate about -y (nose up), flapping relative to the body
      expect_vec_near(s.omega_body, Vec3(0, -2.0, 0), 1e-15, "omega_body");
      expect_vec_near(s.omega_flap, s.omega - s.omega_body, 1e-12, "omega_flap");
      expect_vec_near(s.R_GS * s.omega_S, s.omega_flap, 1e-10, "omega_S in G");
      // omega_S is the angular velocity of R_SW = R_GS^T R_GW
      const Mat3 RSWdot = (p.R_GS.transpose() * p.R_GW - m.R_GS.transpose() * m.R_GW) / (2 * h);
      const Mat3 WS = RSWdot * (s.R_GS.transpose() * s.R_GW).transpose();
      expect_vec_near(s.omega_S, vee(0.5 * (WS - WS.transpose())), 1e-7 * w_scale,
                      "omega_S vs FD of R_SW");
      expect_vec_near(s.alpha_S, (p.omega_S - m.omega_S) / (2 * h), 1e-7 * a_scale,
                      "alpha_S vs FD of omega_S");
    }
  }
}

TEST(WingMotion, BodyPitchAloneRotatesWingAboutMinusY) {
  BodyMotion body;
  body.pitch_rate_rad_s = 3.0;
  const WingMotion m({constant(0.2), constant(0.1), constant(0.3)}, body, Vec3(0, -0.001, 0));
  WingState a, b;
  m.state(0.0, Side::kRight, a);
  m.state(0.1, Side::kRight, b);
  expect_vec_near(a.omega, Vec3(0, -3, 0), 1e-15, "omega");
  expect_vec_near(a.alpha, Vec3::Zero(), 1e-15, "alpha");
  // after 0.1 s the body has pitched nose up by 0.3 rad: R_GB = Ry(-0.3)
  EXPECT_LE((b.R_GB - rot_y(-0.3)).norm(), 1e-14);
  EXPECT_LE((b.R_GW - rot_y(-0.3) * a.R_GW).norm(), 1e-14);
}

// ---------------------------------------------------------------- point kinematics

TEST(WingMotion, PointVelocityAndAccelerationMatchFiniteDifferences) {
  const Flapping fl;
  const Real T = 1 / fl.f, h = 1e-6 * T, H = 1e-4 * T;
  const Real r = 0.035, xi = -0.004; // a point near the tip, behind the rotation axis
  auto pos = [&](Real t, Side side) {
    const WingState s = fl.at(t, side);
    return Vec3(s.hinge_pos + s.point_offset(r, xi));
  };
  const Real v_scale = 2 * kPi * fl.f * 2.0 * r + 1.5;
  const Real a_scale = v_scale * 2 * kPi * fl.f * 2.0;
  for (Side side : {Side::kRight, Side::kLeft}) {
    for (int i = 0; i < 60; ++i) {
      const Real t = (static_cast<Real>(i) + kGolden) * T / 30 - 0.3 * T;
      const WingState s = fl.at(t, side), p = fl.at(t + h, side), m = fl.at(t - h, side);
      // the point offset is a fixed wing-frame vector carried by R_GW
      const Vec3 local = s.R_GW.transpose() * s.point_offset(r, xi);
      expect_vec_near(local, Vec3(xi, -s.hand * r, 0), 1e-14, "point offset in the wing frame");

      const Vec3 v_fd = (pos(t + h, side) - pos(t - h, side)) / (2 * h);
      expect_vec_near(s.point_velocity(r, xi), v_fd, 1e-7 * v_scale, "point velocity");
      const Vec3 a_fd = (p.point_velocity(r, xi) - m.point_velocity(r, xi)) / (2 * h);
      expect_vec_near(s.point_acceleration(r, xi), a_fd, 1e-7 * a_scale,
                      "point acceleration vs FD of velocity");
      // and straight from the position: second difference with a larger step
      // (truncation ~ (H omega)^2 / 12 ~ 1e-6, round-off ~ 1e-16 |x| / H^2 ~ 1e-8 relative)
      const Vec3 a_fd2 = (pos(t + H, side) - 2 * pos(t, side) + pos(t - H, side)) / (H * H);
      expect_vec_near(s.point_acceleration(r, xi), a_fd2, 1e-5 * a_scale,
                      "point acceleration vs second difference of position");

      // the hinge on its own
      expect_vec_near(s.hinge_vel, (p.hinge_pos - m.hinge_pos) / (2 * h), 1e-9, "hinge_vel");
      expect_vec_near(s.hinge_acc, (p.hinge_vel - m.hinge_vel) / (2 * h), 1e-7, "hinge_acc");
      expect_vec_near(s.body_pos, t * Vec3(1.5, 0.1, -0.2), 1e-15, "body_pos");
      expect_vec_near(s.wind, Vec3(-0.3, 0, 0.1), 0, "wind");
      EXPECT_EQ(s.t_s, t);
      EXPECT_EQ(s.side, side);
    }
  }
}

TEST(WingMotion, HingeIsMirroredAndCarriedByTheBody) {
  BodyMotion body;
  body.body_angle_rad = 0.25;
  const Vec3 hinge(0.001, -0.002, 0.0005);
  const WingMotion m({constant(0), constant(0), constant(0)}, body, hinge);
  WingState r, l;
  m.state(0, Side::kRight, r);
  m.state(0, Side::kLeft, l);
  expect_vec_near(r.hinge_pos, rot_y(-0.25) * hinge, 1e-15, "right hinge");
  expect_vec_near(l.hinge_pos, rot_y(-0.25) * (kMirror * hinge), 1e-15, "left hinge");
  EXPECT_GT(l.hinge_pos.y(), 0); // left is +y
}

// ---------------------------------------------------------------- stroke plane and body angle

TEST(WingMotion, StrokePlaneTiltsDownstrokeForwardAndDown) {
  const Real f = 25, T = 1 / f, beta = 0.5, A = 1.0, R = 0.04;
  // phi = -A cos(2 pi f t): downstroke (phi increasing) in the first half cycle
  const auto phi =
      std::make_shared<FourierProgram>(f, 0, std::vector<Real>{-A}, std::vector<Real>{});
  BodyMotion body;
  body.stroke_plane_body_rad = beta;
  const WingMotion m({phi, constant(0), constant(0)}, body, Vec3(0, -0.001, 0));
  for (Side side : {Side::kRight, Side::kLeft}) {
    WingState s;
    m.state(0.25 * T, side, s); // mid downstroke, phi = 0
    const Vec3 v = s.point_velocity(R, 0);
    EXPECT_GT(v.x(), 0);
    EXPECT_LT(v.z(), 0);
    const Real speed = A * 2 * kPi * f * R;
    expect_vec_near(v, speed * Vec3(std::cos(beta), 0, -std::sin(beta)), 1e-9 * speed,
                    "downstroke tip velocity");
    // the stroke plane's dorsal normal leans forward
    expect_vec_near(s.R_GS.col(2), Vec3(std::sin(beta), 0, std::cos(beta)), 1e-15,
                    "stroke-plane normal");
    m.state(0.75 * T, side, s); // mid upstroke: backward and up
    EXPECT_LT(s.point_velocity(R, 0).x(), 0);
    EXPECT_GT(s.point_velocity(R, 0).z(), 0);
  }
}

TEST(WingMotion, BodyAngleAddsToStrokePlaneRelativeToBody) {
  // R_GS = Ry(-chi) Ry(beta_b): the stroke plane relative to the horizontal is beta_b - chi
  const WingState a = pose(0.3, 0.1, 0.7, Side::kRight, 0.5, 0.2);
  const WingState b = pose(0.3, 0.1, 0.7, Side::kRight, 0.3, 0.0);
  EXPECT_LE((a.R_GS - b.R_GS).norm(), 1e-14);
  EXPECT_LE((a.R_GW - b.R_GW).norm(), 1e-14);
  EXPECT_LE((a.R_GB - rot_y(-0.2)).norm(), 1e-15);
  // nose up: the body x axis points up
  EXPECT_GT(a.R_GB.col(0).z(), 0);
}

// ---------------------------------------------------------------- frames

TEST(WingState, ToFrameRoundTrips) {
  const Flapping fl;
  const Vec3 v(0.3, -1.2, 0.7);
  for (Side side : {Side::kRight, Side::kLeft}) {
    const WingState s = fl.at(0.0123, side);
    expect_vec_near(s.to_frame(Frame::kGlobal, v), v, 0, "global");
    expect_vec_near(s.R_GB * s.to_frame(Frame::kBody, v), v, 1e-14, "body");
    expect_vec_near(s.R_GS * s.to_frame(Frame::kStrokePlane, v), v, 1e-14, "stroke plane");
    expect_vec_near(s.R_GW * s.to_frame(Frame::kWing, v), v, 1e-14, "wing");
    for (Frame fr : {Frame::kBody, Frame::kStrokePlane, Frame::kWing})
      EXPECT_NEAR(s.to_frame(fr, v).norm(), v.norm(), 1e-14);
    // the wing axes in the wing frame
    expect_vec_near(s.to_frame(Frame::kWing, s.e_c), Vec3(1, 0, 0), 1e-14, "e_c in W");
    expect_vec_near(s.to_frame(Frame::kWing, s.e_s), Vec3(0, -s.hand, 0), 1e-14, "e_s in W");
    expect_vec_near(s.to_frame(Frame::kWing, s.e_n), Vec3(0, 0, 1), 1e-14, "e_n in W");
    // body velocity in the body frame: chained frames agree
    const Vec3 in_s = s.to_frame(Frame::kStrokePlane, v);
    expect_vec_near(rot_y(0.4) * in_s, s.to_frame(Frame::kBody, v), 1e-14, "R_BS");
  }
}

} // namespace
} // namespace wb
