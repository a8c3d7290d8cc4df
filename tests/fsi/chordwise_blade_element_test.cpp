// Passive chordwise pitch: blade-element aerodynamics loosely coupled to the chordwise beam
// (engine/fsi/chordwise_blade_element.hpp). A fruit-fly section after seed 001 §2.3: f = 218 Hz,
// c = 0.8 mm, R = 2.39 mm, h_s / c = 1.5e-3, rho_w = 1000 kg/m^3, stroke eq. 2.1 (K = 0.01,
// Z = 70 deg), the chord held normal to a horizontal stroke plane (eta = 90 deg) and pitched
// only passively.
//
// The allocation count replaces the global operator new / delete for test_fsi
// (tests/support/alloc_counter.hpp: this is the one file of the executable that includes it).
#include "fsi/chordwise_blade_element.hpp"
#include "fsi/feathering_hinge.hpp"
#include "fsi/flexible_wing_flow.hpp"

#include "core/error.hpp"

#include "support/alloc_counter.hpp"
#include "support/flexible_wing.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

using wbtest::AllocationCounter;

namespace wb {
namespace {

constexpr Real kF = 218;        // seed 001 §2.3 [Hz]
constexpr Real kR = 2.39e-3;    // [m]
constexpr Real kChord = 0.8e-3; // [m]

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4e", x);
  return buf;
}

struct FlySection {
  Wing wing = elliptic_wing(kR, kChord, 0.0, 2.4e-9, 20); // leading-edge axis
  AeroOptions aero;
  WingAngles angles;
  BodyMotion body; // horizontal stroke plane, hover
  Vec3 hinge{0, -0.3e-3, 0};
  FlySection() {
    angles.phi = std::make_shared<AsinCosProgram>(kF, deg(70), 0.01, 0.0); // seed 001 eq. 2.1
    angles.theta = std::make_shared<ConstantProgram>(0.0);
    angles.eta = std::make_shared<ConstantProgram>(deg(90));
  }
  ChordwiseBladeElement make(Real E, ChordwiseOptions o = {}) const {
    o.youngs_modulus_Pa = E;
    return ChordwiseBladeElement(wing, aero, angles, body, hinge, kF, o);
  }
};

TEST(ChordwiseFsiKernels, LoadDistributionKeepsForceAndMoment) {
  std::vector<Real> q(17);
  const Real F = 0.3, c = 2e-3, x_cp = 0.3 * c, rhoU2 = 5;
  chord_load_distribution(F, F * x_cp, c, rhoU2, ChordLoadDistribution::kCentreOfPressure, q);
  // piecewise linear: integrate force and moment about the LE exactly, interval by interval
  Real f = 0, m = 0;
  const Real h = 1.0 / 16;
  for (std::size_t i = 0; i + 1 < q.size(); ++i) {
    const Real x0 = static_cast<Real>(i) * h, x1 = x0 + h, a = q[i], b = q[i + 1];
    f += 0.5 * h * (a + b);
    // int_x0^x1 x (a + (b - a)(x - x0) / h) dx
    m += a * (x1 * x1 - x0 * x0) / 2 +
         (b - a) / h * ((x1 * x1 * x1 - x0 * x0 * x0) / 3 - x0 * (x1 * x1 - x0 * x0) / 2);
  }
  // dimensional: force per span = c rhoU2 int F* dx*, moment = c^2 rhoU2 int x* F* dx*
  EXPECT_NEAR(f * c * rhoU2, F, 1e-12);
  EXPECT_NEAR(m * c * c * rhoU2, F * x_cp, 1e-12);
  chord_load_distribution(F, F * x_cp, c, rhoU2, ChordLoadDistribution::kUniform, q);
  for (Real v : q)
    EXPECT_NEAR(v, F / (c * rhoU2), 1e-12);
}

TEST(ChordwiseFsiKernels, SectionDriveIsTheRigidChordAcceleration) {
  const FlySection s;
  const WingMotion m(s.angles, s.body, s.hinge);
  WingState ws;
  m.state(0.37 / kF, Side::kLeft, ws);
  const Real r = 1.3e-3, c = 0.8e-3, x0 = 0.25;
  const DriveState d = section_drive(ws, r, c, x0, kF);
  for (const Real x : {0.0, 0.3, 0.75, 1.0}) {
    const Real exact = -ws.point_acceleration(r, (x0 - x) * c).dot(ws.e_n) / (c * kF * kF);
    EXPECT_NEAR(d.rigid_transverse_acceleration(x), exact, 1e-9 * std::abs(d.d2h) + 1e-12);
  }
}

TEST(ChordwiseFsi, ScalesFollowSeed001) {
  const FlySection s;
  const ChordwiseBladeElement fsi = s.make(6e8);
  const ChordwiseScales &k = fsi.scales();
  RecordProperty("reduced_frequency", sci(k.reduced_frequency));
  RecordProperty("pi0", sci(k.pi0));
  RecordProperty("pi1", sci(k.pi1));
  RecordProperty("frequency_ratio_E600MPa", sci(k.frequency_ratio));
  EXPECT_NEAR(k.stroke_amplitude_rad, deg(70), 1e-4);
  // hover: k = pi f c / U = c / (2 Z r2)
  EXPECT_NEAR(k.reduced_frequency, k.chord_m / (2 * k.stroke_amplitude_rad * k.r2_m), 1e-12);
  EXPECT_NEAR(k.pi0, 1000 / 1.225 * 1.5e-3 * std::pow(k.reduced_frequency / kPi, 2), 1e-12);
  EXPECT_NEAR(k.frequency_ratio / frequency_ratio(k.pi0, k.pi1), 1.0, 1e-5);
  // the dimensional cantilever with this section's chord
  EXPECT_NEAR(k.first_frequency_hz /
                  cantilever_first_frequency_hz(6e8, 1.5e-3 * k.chord_m, 1000, k.chord_m),
              1.0, 1e-5);
}

// max over one cycle of |F_flexible - F_rigid| / max |F_rigid|, both wings
Real rigid_mismatch(const FlySection &s, ChordwiseBladeElement &fsi) {
  const WingMotion m(s.angles, s.body, s.hinge);
  BladeElementModel bem[2] = {BladeElementModel(s.wing, s.aero), BladeElementModel(s.wing, s.aero)};
  WingState ws;
  WingLoads ld;
  Real worst = 0, scale = 0;
  for (int k = 0; k < fsi.steps_per_cycle(); ++k) {
    EXPECT_TRUE(fsi.step());
    const ChordwiseStep &o = fsi.current();
    for (int side = 0; side < 2; ++side) {
      m.state(o.t_s, static_cast<Side>(side), ws);
      bem[side].evaluate(ws, ld);
      worst = std::max(worst, (o.f_aero_N[side] - ld.f_aero).norm());
      scale = std::max(scale, ld.f_aero.norm());
    }
  }
  return worst / scale;
}

TEST(ChordwiseFsi, StiffChordRecoversRigidForces) {
  // eta = 60 deg: at 90 deg the blade-element lift and rotational force change sign with the
  // sign of the chordwise velocity, so a 1e-9 rad passive angle could flip them
  FlySection s;
  s.angles.eta = std::make_shared<ConstantProgram>(deg(60));
  ChordwiseBladeElement fsi = s.make(1e17);
  const Real err = rigid_mismatch(s, fsi);
  RecordProperty("rigid_force_mismatch", sci(err));
  EXPECT_LT(err, 1e-5);
  EXPECT_LT(std::abs(fsi.current().passive_pitch_rad[0]), 1e-6);
  EXPECT_LT(std::abs(fsi.current().te_deflection_over_chord[1]), 1e-6);
}

TEST(ChordwiseFsi, SofterChordPitchesMoreAndLifts) {
  // E = 100 and 30 GPa: f / f1 = 0.09 and 0.16, trailing-edge deflections of 0.04 c and 0.19 c
  // (the seed's 0.5-0.7 GPa with h_s / c = 1.5e-3 bends the linear beam by chords, docs/BEAM.md)
  const FlySection s;
  ChordwiseBladeElement stiff = s.make(1e11), soft = s.make(3e10);
  const ChordwiseRun rs = stiff.run_until_periodic(40, 2e-5);
  const ChordwiseRun rf = soft.run_until_periodic(40, 2e-5);
  ASSERT_TRUE(rs.ok && rf.ok) << stiff.failure() << soft.failure();
  const ChordwiseCycle &cs = rs.cycles.back(), &cf = rf.cycles.back();
  RecordProperty("stiff_f_over_f1", sci(stiff.scales().frequency_ratio));
  RecordProperty("soft_f_over_f1", sci(soft.scales().frequency_ratio));
  RecordProperty("stiff_passive_amplitude_deg", sci(cs.passive_pitch_amplitude_rad * kRadToDeg));
  RecordProperty("soft_passive_amplitude_deg", sci(cf.passive_pitch_amplitude_rad * kRadToDeg));
  RecordProperty("stiff_cycles", std::to_string(rs.cycles.size()));
  RecordProperty("soft_cycles", std::to_string(rf.cycles.size()));
  RecordProperty("stiff_max_te_over_c", sci(cs.max_te_deflection_over_chord));
  RecordProperty("soft_max_te_over_c", sci(cf.max_te_deflection_over_chord));
  RecordProperty("stiff_mean_lift_uN", sci(cs.mean_force_N.z() * 1e6));
  RecordProperty("soft_mean_lift_uN", sci(cf.mean_force_N.z() * 1e6));
  EXPECT_TRUE(rs.periodic);
  EXPECT_TRUE(rf.periodic);
  EXPECT_GT(cs.passive_pitch_amplitude_rad, deg(1));
  EXPECT_GT(cf.passive_pitch_amplitude_rad, 2 * cs.passive_pitch_amplitude_rad);
  EXPECT_LT(cf.max_te_deflection_over_chord, 0.3); // still a small deflection
  // symmetric hover: both wings deflect alike, no mean passive pitch
  EXPECT_LT(std::abs(cf.passive_pitch_mean_rad), 0.01 * cf.passive_pitch_amplitude_rad);
  Real lr = 0;
  for (const ChordwiseStep &o : soft.last_cycle())
    lr = std::max(lr, std::abs(o.passive_pitch_rad[0] - o.passive_pitch_rad[1]));
  EXPECT_LT(lr, 1e-9);
  // the trailing edge lags: delta opposes the stroke velocity, which turns the vertical chord
  // towards a lifting angle of attack; the rigid vertical chord lifts little
  Real corr = 0;
  for (const ChordwiseStep &o : soft.last_cycle())
    corr += o.passive_pitch_rad[0] * s.angles.phi->eval(o.t_s).d1;
  EXPECT_LT(corr, 0);
  ChordwiseBladeElement rigid = s.make(1e17);
  const ChordwiseCycle cr = rigid.run_cycle();
  RecordProperty("rigid_mean_lift_uN", sci(cr.mean_force_N.z() * 1e6));
  EXPECT_GT(cs.mean_force_N.z(), cr.mean_force_N.z());
  EXPECT_GT(cf.mean_force_N.z(), cs.mean_force_N.z());
}

TEST(ChordwiseFsi, CouplingConvergesWithTimeStep) {
  // the periodic passive amplitude at 100, 200, 400 and 800 steps per cycle
  const FlySection s;
  std::vector<Real> amp;
  for (const int steps : {100, 200, 400, 800}) {
    ChordwiseOptions o;
    o.steps_per_cycle = steps;
    ChordwiseBladeElement fsi = s.make(3e10, o);
    const ChordwiseRun r = fsi.run_cycles(6);
    ASSERT_TRUE(r.ok);
    amp.push_back(r.cycles.back().passive_pitch_amplitude_rad);
    RecordProperty("amplitude_deg_" + std::to_string(steps), sci(amp.back() * kRadToDeg));
  }
  for (std::size_t i = 2; i < amp.size(); ++i)
    EXPECT_LT(std::abs(amp[i] - amp[i - 1]), std::abs(amp[i - 1] - amp[i - 2]));
  EXPECT_LT(std::abs(amp[3] - amp[2]) / amp[3], 0.01);
}

TEST(ChordwiseFsi, TrailingEdgeAngleFeedbackFlutters) {
  // the same chord fed back through atan(v_TE / c) instead of the fitted line: the pitch-rate
  // loads drive the second bending mode (see the header) and the passive pitch grows
  const FlySection s;
  ChordwiseOptions o;
  o.passive_angle = PassiveAngle::kTrailingEdge;
  ChordwiseBladeElement te = s.make(3e10, o), fit = s.make(3e10);
  const ChordwiseRun rt = te.run_cycles(12), rf = fit.run_cycles(12);
  ASSERT_TRUE(rt.ok && rf.ok);
  RecordProperty("te_angle_amplitude_deg",
                 sci(rt.cycles.back().passive_pitch_amplitude_rad * kRadToDeg));
  EXPECT_GT(rt.cycles.back().passive_pitch_amplitude_rad,
            3 * rf.cycles.back().passive_pitch_amplitude_rad);
  EXPECT_GT(rt.cycles.back().change_rad, 0.1);
  EXPECT_LT(rf.cycles.back().change_rad, 1e-4);
}

TEST(ChordwiseFsi, UniformLoadAndHingedChordRun) {
  const FlySection s;
  ChordwiseOptions o;
  o.load_distribution = ChordLoadDistribution::kUniform;
  ChordwiseBladeElement uni = s.make(3e10, o);
  const ChordwiseRun ru = uni.run_cycles(3);
  ASSERT_TRUE(ru.ok) << uni.failure();
  EXPECT_EQ(ru.cycles.size(), 3u);
  EXPECT_TRUE(std::isinf(ru.cycles[0].change_rad));
  EXPECT_GT(ru.cycles.back().passive_pitch_amplitude_rad, 0);
  o = ChordwiseOptions{};
  o.leading_edge = LeadingEdge::kHinged;
  o.hinge_stiffness = 0.05;
  ChordwiseBladeElement hinged = s.make(1e11, o);
  const ChordwiseRun rh = hinged.run_cycles(3);
  ASSERT_TRUE(rh.ok) << hinged.failure();
  EXPECT_GT(rh.cycles.back().passive_pitch_amplitude_rad, 0);
}

TEST(ChordwiseFsi, BadOptionsThrow) {
  const FlySection s;
  ChordwiseOptions o;
  o.steps_per_cycle = 5;
  EXPECT_THROW((void)s.make(6e8, o), SimError);
  EXPECT_THROW((void)s.make(-1), SimError);
  o = ChordwiseOptions{};
  o.thickness_over_chord = 0;
  try {
    (void)s.make(6e8, o);
    ADD_FAILURE() << "no error";
  } catch (const SimError &e) {
    EXPECT_NE(std::string(e.what()).find("thickness"), std::string::npos) << e.what();
  }
  o = ChordwiseOptions{};
  o.elements = 0; // the beam's own check
  EXPECT_THROW((void)s.make(6e8, o), SimError);
}

TEST(ChordwiseFsi, StepDoesNotAllocate) {
  {
    AllocationCounter probe;
    auto p = std::make_unique<double>(1.0);
    if (probe.stop() == 0)
      FAIL() << "the allocation counter counts nothing: operator new is not replaced";
  }
  const FlySection s;
  ChordwiseBladeElement fsi = s.make(3e10);
  ASSERT_TRUE(fsi.step());
  Real sink = 0;
  AllocationCounter counter;
  for (int k = 0; k < 3 * fsi.steps_per_cycle(); ++k) {
    (void)fsi.step();
    sink += fsi.current().f_aero_total_N.z();
  }
  const ChordwiseCycle c = fsi.run_cycle();
  const long long n = counter.stop();
  EXPECT_TRUE(std::isfinite(sink + c.mean_force_N.z()));
  EXPECT_EQ(n, 0);
}

TEST(FeatheringHinge, StepDoesNotAllocate) {
  // the hinge's time loop (fsi/feathering_hinge.hpp) shares this binary's allocation counter
  {
    AllocationCounter probe;
    auto p = std::make_unique<double>(1.0);
    if (probe.stop() == 0)
      FAIL() << "the allocation counter counts nothing: operator new is not replaced";
  }
  const Wing wing = elliptic_wing(0.05, 0.018, 0.25, 4.5e-5, 20);
  const Real f = 25;
  WingAngles a{
      std::make_shared<FourierProgram>(f, 0.0, std::vector<Real>{-1.0}, std::vector<Real>{0.0}),
      std::make_shared<ConstantProgram>(0.0),
      std::make_shared<FourierProgram>(f, kPi / 2, std::vector<Real>{0.0},
                                       std::vector<Real>{-0.7})};
  BodyMotion body;
  body.velocity_m_s = Vec3(2, 0, 0);
  for (const auto coupling : {HingeOptions::Coupling::kLoose, HingeOptions::Coupling::kTight}) {
    HingeOptions o;
    o.stiffness_Nm_per_rad = 2.8e-4;
    o.coupling = coupling;
    FeatheringHinge h(wing, a, body, Vec3(0, -0.004, 0), AeroOptions{}, o, f, 1 / (f * 200));
    ASSERT_TRUE(h.start(0.0)) << h.failure();
    ImpulseDisturbance d;
    d.force_N = Vec3(0, 0, -0.05);
    d.start_s = 0.5 / f;
    d.duration_s = 0.1 / f;
    h.set_disturbance(d);
    Real sink = 0;
    AllocationCounter counter;
    for (int k = 0; k < 400; ++k) {
      ASSERT_TRUE(h.step()) << h.failure();
      sink += h.eta(Side::kRight).v + h.loads(Side::kLeft).f_aero.z();
    }
    const long long n = counter.stop();
    EXPECT_TRUE(std::isfinite(sink));
    EXPECT_EQ(n, 0);
  }
}

TEST(FlexibleWingFlow, CoupledStepDoesNotAllocate) {
  // the 2D Navier-Stokes strip with the beam (fsi/flexible_wing_flow.hpp): flow checkpoint,
  // beam copy, sub-iterations and the chord's mask, within a cycle after one warm-up cycle
  FlexibleWingSetup s = wbtest::tiny_flexible_wing();
  s.tolerance = 1e-9; // several sub-iterations per step
  FlexibleWingFlow w(s, FlapControls{});
  ASSERT_TRUE(w.run_cycles(1)) << w.failure();
  for (int k = 0; k < 10; ++k)
    ASSERT_TRUE(w.step()) << w.failure();
  const long long flow0 = w.work_flow_steps();
  Real sink = 0;
  AllocationCounter counter;
  for (int k = 0; k < 100; ++k) {
    (void)w.step();
    sink += w.sample().X_N;
  }
  const long long n = counter.stop();
  ASSERT_TRUE(w.ok()) << w.failure();
  EXPECT_GT(w.work_flow_steps() - flow0, 100); // the sub-iterations ran
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(n, 0);
}

} // namespace
} // namespace wb
