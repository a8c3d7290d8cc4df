// Seed 001's chordwise flexible wing strip in 2D Navier-Stokes flow
// (engine/fsi/flexible_wing_flow.hpp). Small grids (8 cells per chord, a 10 x 8 chord box):
// the coupling, checkpoints, geometry and book-keeping are checked here; the physics at
// resolution is the recorded validation (docs/VALIDATION.md, bench/flexible_wing).
#include "fsi/flexible_wing_flow.hpp"

#include "core/error.hpp"

#include "support/flexible_wing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace wb {
namespace {

FlexibleWingSetup tiny() { return wbtest::tiny_flexible_wing(); }

TEST(FlexibleWingKinematics, FlappingAngleIsEq21WithItsDerivatives) {
  FlapControls c;
  c.amplitude_rad = 1.2;
  c.offset_rad = 0.1;
  const Real f = 218, K = 0.01;
  // eq. 2.1 at tau = 0 is the amplitude plus the offset, at tau = 1/4 the offset
  EXPECT_NEAR(FlexibleWingFlow::flapping_angle(0, f, K, c).v, 1.3, 1e-12);
  EXPECT_NEAR(FlexibleWingFlow::flapping_angle(0.25 / f, f, K, c).v, 0.1, 1e-12);
  for (Real tau : {0.05, 0.3, 0.61, 0.9}) {
    const Real t = tau / f, e = 1e-8 / f;
    const Jet j = FlexibleWingFlow::flapping_angle(t, f, K, c);
    const Real d1 = (FlexibleWingFlow::flapping_angle(t + e, f, K, c).v -
                     FlexibleWingFlow::flapping_angle(t - e, f, K, c).v) /
                    (2 * e);
    const Real d2 = (FlexibleWingFlow::flapping_angle(t + e, f, K, c).d1 -
                     FlexibleWingFlow::flapping_angle(t - e, f, K, c).d1) /
                    (2 * e);
    EXPECT_NEAR(j.d1, d1, 1e-6 * std::abs(d1) + 1e-3) << tau;
    EXPECT_NEAR(j.d2, d2, 1e-5 * std::abs(d2) + 1) << tau;
    // K = 0.01 keeps it nearly sinusoidal
    EXPECT_NEAR(j.v, 0.1 + 1.2 * std::cos(2 * kPi * tau), 2e-5) << tau;
  }
}

TEST(FlexibleWingFlow, ScalesFollowSeed001) {
  const FlexibleWingSetup s = tiny();
  FlapControls c; // Z = 72 deg (Table 1, f / f1 = 0.414)
  FlexibleWingFlow w(s, c);
  const auto &sc = w.scales();
  EXPECT_NEAR(sc.reference_velocity_m_s, 2 * kPi * 218 * 1.31e-3 * c.amplitude_rad, 1e-12);
  // k = pi f c / U = c / (2 Z r2) (seed 001 appendix A); Table 1: 0.244 at Z = 72 deg
  EXPECT_NEAR(sc.reduced_frequency, 0.8e-3 / (2 * c.amplitude_rad * 1.31e-3), 1e-12);
  EXPECT_NEAR(sc.reduced_frequency, 0.244, 0.0015); // Table 1 rounds Z and k
  EXPECT_NEAR(sc.frequency_ratio, 0.414, 1e-9);
  EXPECT_NEAR(sc.reynolds, sc.reference_velocity_m_s * 0.8e-3 / 1.7073e-5, 1e-9);
  EXPECT_EQ(sc.cells_x, 80);
  EXPECT_EQ(sc.cells_y, 64);
  EXPECT_GT(sc.steps_per_cycle, 100);
  // the sponge: the solver's default 0.1 w / U unless the setup gives eta_sp
  EXPECT_NEAR(w.flow().sponge_time(), 0.1 * s.sponge_chords * 0.8e-3 / sc.reference_velocity_m_s,
              1e-15);
  FlexibleWingSetup t = s;
  t.sponge_time_s = 2.5e-4;
  EXPECT_EQ(FlexibleWingFlow(t, c).flow().sponge_time(), 2.5e-4);
}

TEST(FlexibleWingFlow, YoungsModulusAndFrequencyRatioAgree) {
  FlexibleWingSetup s = tiny();
  FlexibleWingFlow a(s, FlapControls{});
  s.youngs_modulus_Pa = a.scales().youngs_modulus_Pa;
  FlexibleWingFlow b(s, FlapControls{});
  EXPECT_NEAR(b.scales().frequency_ratio, 0.414, 1e-9);
  // f / f1 scales as E^-1/2
  s.youngs_modulus_Pa *= 4;
  FlexibleWingFlow c(s, FlapControls{});
  EXPECT_NEAR(c.scales().frequency_ratio, 0.207, 1e-9);
}

TEST(FlexibleWingFlow, BadInputNamesTheField) {
  auto pointer_of = [](FlexibleWingSetup s, FlapControls c) -> std::string {
    try {
      FlexibleWingFlow w(s, c);
    } catch (const SimError &e) {
      return e.problems().front().pointer;
    }
    return "";
  };
  FlexibleWingSetup s = tiny();
  s.cells_per_chord = 4;
  EXPECT_EQ(pointer_of(s, {}), "/flexible_wing/cells_per_chord");
  s = tiny();
  s.domain_width_chords = 5; // the stroke is 4.1 chords
  EXPECT_EQ(pointer_of(s, {}), "/flexible_wing/domain_width_chords");
  s = tiny();
  s.mask_thickness_cells = 2;
  EXPECT_EQ(pointer_of(s, {}), "/flexible_wing/mask_thickness_cells");
  s = tiny();
  s.sponge_time_s = -1e-4;
  EXPECT_EQ(pointer_of(s, {}), "/flexible_wing/sponge_time_s");
  s = tiny();
  s.flexible = false; // no schedule
  EXPECT_EQ(pointer_of(s, {}), "/flexible_wing/pitch_schedule_deg");
  s = tiny();
  FlapControls c;
  c.amplitude_rad = -1;
  EXPECT_EQ(pointer_of(s, c), "/flexible_wing/controls/amplitude_deg");
}

TEST(FlexibleWingFlow, CheckpointRestoreRepeatsTheRunExactly) {
  FlexibleWingFlow w(tiny(), FlapControls{});
  const int N = w.scales().steps_per_cycle;
  for (int k = 0; k < N - 30; ++k)
    ASSERT_TRUE(w.step()) << w.failure();
  auto cp = w.make_checkpoint();
  // across a cycle's end, with a wind set on the way
  auto run = [&](std::vector<Real> &out) {
    for (int k = 0; k < 60; ++k) {
      if (k == 10)
        w.set_wind(Eigen::Vector2d(-0.1, 0.05));
      ASSERT_TRUE(w.step()) << w.failure();
      out.push_back(w.sample().X_N);
      out.push_back(w.sample().passive_pitch_rad);
    }
    out.push_back(w.cycle_samples().back().Z_N);
    out.push_back(w.cycle_chords().back().back().x());
  };
  std::vector<Real> first, second;
  run(first);
  ASSERT_EQ(w.cycles().size(), 1u);
  w.restore(*cp);
  EXPECT_EQ(w.steps(), N - 30);
  EXPECT_TRUE(w.cycles().empty());
  EXPECT_EQ(w.wind(), Eigen::Vector2d::Zero());
  run(second);
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t k = 0; k < first.size(); ++k)
    EXPECT_EQ(first[k], second[k]) << k;
}

TEST(FlexibleWingFlow, SubiterationsMeetTheInterfaceTolerance) {
  FlexibleWingSetup s = tiny();
  s.tolerance = 1e-10;
  FlexibleWingFlow w(s, FlapControls{});
  int total = 0;
  for (int k = 0; k < 60; ++k) {
    ASSERT_TRUE(w.step()) << w.failure();
    EXPECT_LT(w.sample().residual, 1e-10) << k;
    EXPECT_LT(w.sample().subiterations, s.max_subiterations) << k;
    total += w.sample().subiterations;
  }
  // a tight tolerance needs more than the predictor (the coupling is strong)
  EXPECT_GT(total, 60);
}

TEST(FlexibleWingFlow, NodalLoadsAddUpToTheBodysForce) {
  FlexibleWingSetup s = tiny();
  FlexibleWingFlow w(s, FlapControls{});
  const Real span = s.wings * s.wing_length_m;
  for (int k = 0; k < 50; ++k) {
    if (k == 25) // a uniform shift of the flow keeps the book-keeping consistent
      w.set_wind(Eigen::Vector2d(0.2, 0));
    ASSERT_TRUE(w.step()) << w.failure();
    // the insect's force from the chord's nodal loads against the solver's body force
    const auto &f = w.flow().loads(0).force; // per unit span [N/m]
    EXPECT_NEAR(w.sample().force_X_N, span * f.x(), 1e-9 * span * f.norm()) << k;
    EXPECT_NEAR(w.sample().force_Y_N, span * f.y(), 1e-9 * span * f.norm()) << k;
  }
}

TEST(FlexibleWingFlow, ChordStaysInextensibleAndClamped) {
  FlexibleWingSetup s = tiny();
  FlexibleWingFlow w(s, FlapControls{});
  Real max_pitch = 0;
  for (int k = 0; k < w.scales().steps_per_cycle / 2; ++k) {
    ASSERT_TRUE(w.step()) << w.failure();
    const auto &p = w.chord_points();
    Real length = 0;
    for (std::size_t i = 1; i < p.size(); ++i)
      length += (p[i] - p[i - 1]).norm();
    // the trapezoid of (cos psi, sin psi) keeps each element's chord within its length
    EXPECT_LE(length, s.chord_m * (1 + 1e-12));
    EXPECT_GT(length, 0.97 * s.chord_m);
    // clamped: the slope is zero at the leading edge, so the first element turns by half
    // the angle at its far node only, and the second element by more
    const Eigen::Vector2d e1 = (p[1] - p[0]).normalized(), e2 = (p[2] - p[1]).normalized();
    EXPECT_LE(std::abs(e1.x()), std::abs(e2.x()) + 0.01) << k;
    EXPECT_LT(std::abs(e1.x()), 0.3) << k;
    max_pitch = std::max(max_pitch, std::abs(w.sample().passive_pitch_rad));
  }
  EXPECT_GT(max_pitch, 0.2); // the wing does pitch passively
}

TEST(FlexibleWingFlow, AStiffWingFliesLikeTheRigidOneWithoutPitch) {
  FlexibleWingSetup s = tiny();
  s.frequency_ratio = 0.02; // 600 times stiffer than seed 001's
  FlexibleWingFlow flex(s, FlapControls{});
  FlexibleWingSetup r = tiny();
  r.flexible = false;
  r.pitch_schedule_rad.assign(8, 0.0);
  FlexibleWingFlow rigid(r, FlapControls{});
  ASSERT_TRUE(flex.run_cycles(1)) << flex.failure();
  ASSERT_TRUE(rigid.run_cycles(1)) << rigid.failure();
  const auto &a = flex.cycles().back(), &b = rigid.cycles().back();
  EXPECT_LT(a.max_te_deflection_over_chord, 0.01);
  EXPECT_LT(std::max(std::abs(a.pitch_min_rad), std::abs(a.pitch_max_rad)), 0.01);
  // a chord at 90 deg to the stroke: drag only, its cycle mean small against its peak
  Real peak = 0;
  for (const auto &x : rigid.cycle_samples())
    peak = std::max(peak, std::abs(x.X_N));
  EXPECT_NEAR(a.mean_X_N, b.mean_X_N, 0.02 * peak);
  EXPECT_NEAR(a.mean_Z_N, b.mean_Z_N, 0.02 * peak);
}

TEST(FlexibleWingFlow, RigidWingFollowsItsSchedule) {
  FlexibleWingSetup s = tiny();
  s.flexible = false;
  for (int k = 0; k < 16; ++k)
    s.pitch_schedule_rad.push_back(0.6 * std::sin(2 * kPi * k / 16.0));
  FlexibleWingFlow w(s, FlapControls{});
  for (int k = 0; k < 80; ++k) {
    ASSERT_TRUE(w.step()) << w.failure();
    const auto &p = w.chord_points();
    const Real want = w.sample().passive_pitch_rad;
    // beta = 0, zero attitude: e_c = (0, -1), e_s = (1, 0); pitch from e_c towards e_s
    const Eigen::Vector2d d = p.back() - p.front();
    EXPECT_NEAR(std::atan2(d.x(), -d.y()), want, 1e-12) << k;
    EXPECT_NEAR(d.norm(), s.chord_m, 1e-12);
    // the spline through the samples: sin within 1 %
    EXPECT_NEAR(want, 0.6 * std::sin(2 * kPi * w.sample().tau), 0.006);
    EXPECT_EQ(w.sample().subiterations, 1);
  }
}

TEST(FlexibleWingFlow, ControlsBlendInSmoothly) {
  FlexibleWingSetup s = tiny();
  s.flexible = false;
  s.pitch_schedule_rad.assign(8, 0.0);
  FlexibleWingFlow w(s, FlapControls{});
  FlapControls c;
  c.amplitude_rad = 60 * kPi / 180;
  c.offset_rad = 5 * kPi / 180;
  w.set_controls(c, 1);
  Real prev = w.chord_points().front().x();
  Real max_jump = 0;
  for (int k = 0; k < 2 * w.scales().steps_per_cycle; ++k) {
    ASSERT_TRUE(w.step()) << w.failure();
    const Real x = w.chord_points().front().x();
    max_jump = std::max(max_jump, std::abs(x - prev));
    prev = x;
  }
  // no step moves the leading edge by more than the stroke speed allows
  EXPECT_LT(max_jump, 1.2 * w.scales().reference_velocity_m_s * w.scales().dt_s);
  // after the blend: eq. 2.1 with the new controls
  EXPECT_NEAR(w.sample().stroke_rad,
              FlexibleWingFlow::flapping_angle(w.time(), s.frequency_hz, s.K, c).v, 1e-12);
}

TEST(FlexibleWingFlow, AWindIsTheBodyFlyingTheOtherWay) {
  FlexibleWingSetup s = tiny();
  s.flexible = false;
  s.pitch_schedule_rad = {0.5, 0.0, -0.5, 0.0};
  FlexibleWingFlow moving(s, FlapControls{}), held(s, FlapControls{}), still(s, FlapControls{});
  BodyPlaneState b;
  b.u_m_s = 0.3; // forward, 13 % of U
  moving.set_body(b, BodyMode::kPrescribed);
  held.set_wind(Eigen::Vector2d(-0.3, 0));
  Real galilean = 0, effect = 0;
  for (int k = 0; k < 60; ++k) {
    ASSERT_TRUE(moving.step()) << moving.failure();
    ASSERT_TRUE(held.step()) << held.failure();
    ASSERT_TRUE(still.step()) << still.failure();
    auto diff = [](const FlexibleWingFlow &x, const FlexibleWingFlow &y) {
      return std::hypot(x.sample().X_N - y.sample().X_N, x.sample().Z_N - y.sample().Z_N);
    };
    galilean += diff(moving, held);
    effect += diff(moving, still);
  }
  EXPECT_GT(moving.body().x_m, 0);
  EXPECT_EQ(held.body().x_m, 0);
  // the same relative motion; what is left is the mask's discretisation at other grid
  // positions (8 cells per chord; the moving wing crosses 2.4 cells)
  EXPECT_LT(galilean, 0.3 * effect);
}

TEST(FlexibleWingFlow, FreeBodyFallsByTheWeightLessTheLift) {
  FlexibleWingSetup s = tiny();
  FlapControls c;
  c.amplitude_rad = 20 * kPi / 180; // too little to hover
  FlexibleWingFlow w(s, c);
  ASSERT_TRUE(w.run_cycles(1)) << w.failure();
  w.set_body(w.body(), BodyMode::kFree);
  ASSERT_TRUE(w.run_cycles(1)) << w.failure();
  const auto &cy = w.cycles().back();
  const Real T = 1 / s.frequency_hz;
  // semi-implicit Euler with the loads of each step: the vertical velocity after one cycle
  const Real expected = T * (cy.mean_force_Y_N / s.mass_kg - s.gravity_m_s2);
  const Real vy = -w.body().w_m_s * std::cos(w.body().theta_rad) +
                  w.body().u_m_s * std::sin(w.body().theta_rad);
  EXPECT_LT(cy.mean_force_Y_N, 0.5 * w.scales().weight_N);
  EXPECT_NEAR(vy, expected, 0.05 * std::abs(expected));
  EXPECT_LT(w.body().y_m, 0);
}

} // namespace
} // namespace wb
