// A flapping ellipse in hover at Re = 100 (Wang 2000's 2D hovering kinematics): the mean
// vertical force follows the quasi-steady model's trend with the mid-stroke angle of attack,
// the mean horizontal force vanishes by symmetry, and the penalization force agrees with the
// momentum balance of a control volume around the stroke (docs/CFD.md).
#include "aero/coefficients.hpp"
#include "cfd/flow_run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace {

using namespace wb;
using namespace wb::cfd;

// chord 1, stroke amplitude A = 2.8 chords, peak speed U = 1, Re = U c / nu = 100
struct Hover {
  Real A = 2.8, U = 1, nu = 0.01;
  Real alpha_mid_rad = deg(45); // geometric angle of attack at mid-stroke
  Real omega() const { return 2 * U / A; }
  Real period() const { return 2 * kPi / omega(); }
  // x = A/2 cos(omega t); the chord's angle from +x: pi/2 + (pi/2 - alpha_mid) sin(omega t),
  // so the leading edge leads on both strokes and the wing is vertical at reversal
  Pose2 pose(Real t) const {
    const Real w = omega(), b = kPi / 2 - alpha_mid_rad;
    Pose2 p;
    p.centre = Eigen::Vector2d(0.5 * A * std::cos(w * t), 0);
    p.velocity = Eigen::Vector2d(-0.5 * A * w * std::sin(w * t), 0);
    p.angle_rad = kPi / 2 + b * std::sin(w * t);
    p.rate_rad_s = b * w * std::cos(w * t);
    return p;
  }
  // quasi-steady mean vertical force coefficient over a cycle, Wang, Birch & Dickinson
  // 2004's 2D translational coefficients (aero/coefficients.hpp), F / (1/2 rho U^2 c)
  Real quasi_steady_vertical() const {
    const auto k = TranslationalCoefficients::wang2004();
    const int n = 2000;
    Real sum = 0;
    for (int i = 0; i < n; ++i) {
      const Real t = period() * (i + 0.5) / n;
      const Pose2 p = pose(t);
      const Real speed = std::abs(p.velocity.x());
      // angle between the chord line and the stroke direction
      const Real alpha =
          std::abs(std::atan2(std::sin(p.angle_rad), std::abs(std::cos(p.angle_rad))));
      const Real a = std::min(alpha, kPi - alpha);
      sum += speed * speed * k.lift(std::min(a, kPi / 2)) / (U * U);
    }
    return sum / n;
  }
};

struct HoverResult {
  Real cv = 0, ch = 0, cv_cv = 0, ch_cv = 0;
};

HoverResult fly(const Hover &hv) {
  FlowConfig<2> c;
  const int ppd = 16;
  c.h_m = 1.0 / ppd;
  c.cells = {10 * ppd, 10 * ppd};
  c.origin_m = VecD<2>(-5, -6);
  c.viscosity_m2_s = hv.nu;
  c.sponge_width_m = 1.5;
  c.reference_speed_m_s = hv.U;
  FlowSolver<2> s(c);
  Shape2 e;
  e.kind = Shape2::Kind::kEllipse;
  e.a = 0.5;
  e.b = 0.125; // thickness 1/4 chord: 4 cells, a solid core of a cell (docs/CFD.md "Mask")
  RigidBody2 wing(e, [&](Real t) { return hv.pose(t); });
  s.add_body(&wing, true);
  FlowRunOptions<2> o;
  o.duration_s = 1.5 * hv.period();
  o.control_volume = Box<2>{VecD<2>(-2.5, -2.5), VecD<2>(2.5, 2)};
  const auto r = run_flow(s, o);
  EXPECT_EQ(r.status, FlowRunResult<2>::Status::kOk) << r.reason;
  HoverResult out;
  int n = 0;
  // the last whole cycle
  const Real t0 = o.duration_s - hv.period();
  for (const auto &smp : r.history) {
    if (smp.t_s <= t0)
      continue;
    const Real q = 0.5 * hv.U * hv.U; // 1/2 rho U^2 c with rho = c = 1
    out.ch += smp.dt_s * smp.loads[0].force.x() / q;
    out.cv += smp.dt_s * smp.loads[0].force.y() / q;
    out.ch_cv += smp.dt_s * smp.control_volume_force->x() / q;
    out.cv_cv += smp.dt_s * smp.control_volume_force->y() / q;
    ++n;
  }
  const Real T = hv.period();
  out.ch /= T;
  out.cv /= T;
  out.ch_cv /= T;
  out.cv_cv /= T;
  EXPECT_GT(n, 100);
  EXPECT_LT(r.max_divergence_1_s, 1e-8);
  return out;
}

TEST(CfdPhysics, HoverFlappingEllipseFollowsTheQuasiSteadyTrendAndBalancesMomentum) {
  Hover h45;
  Hover h20 = h45, h70 = h45;
  h20.alpha_mid_rad = deg(20);
  h70.alpha_mid_rad = deg(70);
  const HoverResult r45 = fly(h45), r20 = fly(h20), r70 = fly(h70);
  const Real q45 = h45.quasi_steady_vertical(), q20 = h20.quasi_steady_vertical(),
             q70 = h70.quasi_steady_vertical();
  std::printf("mean vertical C (CFD / control volume / quasi-steady): 20 deg %.3f / %.3f / %.3f, "
              "45 deg %.3f / %.3f / %.3f, 70 deg %.3f / %.3f / %.3f; horizontal at 45: %.3f\n",
              r20.cv, r20.cv_cv, q20, r45.cv, r45.cv_cv, q45, r70.cv, r70.cv_cv, q70, r45.ch);
  // weight support in hover, of the quasi-steady size (2D CFD of this stroke: 0.6-1.4 of it)
  EXPECT_GT(r45.cv, 0.5 * q45);
  EXPECT_LT(r45.cv, 1.5 * q45);
  // the trend: 45 deg lifts more than 20 or 70 deg, as sin(2 alpha) says
  EXPECT_GT(r45.cv, r20.cv);
  EXPECT_GT(r45.cv, r70.cv);
  // symmetric strokes: a small mean horizontal force (what is left is the start from rest at
  // one stroke end, within 1.5 cycles: 16 % of the vertical force at 12 x 12 chords)
  EXPECT_LT(std::abs(r45.ch), 0.25 * r45.cv);
  // momentum balance of the box around the stroke against the penalization force
  EXPECT_NEAR(r45.cv_cv / r45.cv, 1.0, 0.05);
  EXPECT_NEAR(r20.cv_cv / r20.cv, 1.0, 0.05);
}

} // namespace
