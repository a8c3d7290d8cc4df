// Chordwise Euler-Bernoulli beam (engine/structure/chordwise_beam.hpp, seed 001 eq. A3):
// statics and natural frequencies against the closed-form beam solutions, the energy
// identities of the Newmark average-acceleration rule, the rigid limit of a moving leading
// edge, input validation and an allocation-free step(). Figures in docs/BEAM.md.
//
// The allocation count replaces the global operator new / delete for test_structure
// (tests/support/alloc_counter.hpp: this is the one file of the executable that includes it).
#include "structure/chordwise_beam.hpp"

#include "core/error.hpp"

#include "support/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <tuple>
#include <vector>

using wbtest::AllocationCounter;

namespace wb {
namespace {

BeamParams clamped(int elements, Real pi0 = 1, Real pi1 = 1, Real length = 1) {
  BeamParams p;
  p.elements = elements;
  p.pi0 = pi0;
  p.pi1 = pi1;
  p.length = length;
  return p;
}

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", x);
  return buf;
}

std::vector<Real> uniform(const ChordwiseBeam &b, Real q) {
  return std::vector<Real>(static_cast<std::size_t>(b.node_count()), q);
}

// full DOF vector (v0, slope0, v1, ...) of a static solution
std::vector<Real> dofs_of(const StaticDeflection &s) {
  std::vector<Real> d;
  for (std::size_t i = 0; i < s.deflection.size(); ++i) {
    d.push_back(s.deflection[i]);
    d.push_back(s.slope[i]);
  }
  return d;
}

// ---- statics: exact nodal values of Hermite elements for polynomial loads ----

TEST(ChordwiseBeamStatic, UniformLoadClampedTipAndCurve) {
  // v(x) = q x^2 (6 L^2 - 4 L x + x^2) / (24 EI), tip q L^4 / (8 EI)
  const Real EI = 2.5, q = 0.7, L = 1.3;
  const ChordwiseBeam beam(clamped(10, 1, EI, L));
  const StaticDeflection s = beam.static_deflection(uniform(beam, q));
  const Real tip = q * std::pow(L, 4) / (8 * EI);
  EXPECT_NEAR(s.deflection.back() / tip, 1.0, 1e-12);
  Real worst = 0;
  for (int i = 0; i < beam.node_count(); ++i) {
    const Real x = beam.node_position(i);
    const Real exact = q * x * x * (6 * L * L - 4 * L * x + x * x) / (24 * EI);
    const Real slope = q * x * (3 * L * L - 3 * L * x + x * x) / (6 * EI);
    worst = std::max(worst, std::abs(s.deflection[static_cast<std::size_t>(i)] - exact) / tip);
    EXPECT_NEAR(s.slope[static_cast<std::size_t>(i)], slope, 1e-12 * tip);
  }
  RecordProperty("uniform_load_max_curve_error_over_tip", sci(worst));
  EXPECT_LT(worst, 1e-12);
  // tip slope q L^3 / (6 EI)
  EXPECT_NEAR(s.slope.back(), q * L * L * L / (6 * EI), 1e-12);
}

TEST(ChordwiseBeamStatic, TipLoadCantilever) {
  // v(x) = P x^2 (3 L - x) / (6 EI), tip P L^3 / (3 EI), tip slope P L^2 / (2 EI)
  const Real EI = 0.4, P = -0.3, L = 1;
  const ChordwiseBeam beam(clamped(6, 1, EI, L));
  const StaticDeflection s = beam.static_deflection({}, P);
  for (int i = 0; i < beam.node_count(); ++i) {
    const Real x = beam.node_position(i);
    EXPECT_NEAR(s.deflection[static_cast<std::size_t>(i)], P * x * x * (3 * L - x) / (6 * EI),
                1e-13);
  }
  EXPECT_NEAR(s.deflection.back(), P / (3 * EI), 1e-13);
  EXPECT_NEAR(s.slope.back(), P / (2 * EI), 1e-13);
}

TEST(ChordwiseBeamStatic, LinearlyVaryingLoad) {
  // q(x) = q0 (1 - x / L) (largest at the clamp): tip q0 L^4 / (30 EI)
  const Real EI = 1.7, q0 = 2;
  const ChordwiseBeam beam(clamped(8, 1, EI));
  std::vector<Real> q;
  for (int i = 0; i < beam.node_count(); ++i)
    q.push_back(q0 * (1 - beam.node_position(i)));
  EXPECT_NEAR(beam.static_deflection(q).deflection.back() / (q0 / (30 * EI)), 1.0, 1e-12);
}

TEST(ChordwiseBeamStatic, HingedWithSpringAndFreePin) {
  // pin with spring k at the LE, tip load P: rigid rotation P L / k plus the cantilever bending
  BeamParams p = clamped(8, 1, 2.0);
  p.leading_edge = LeadingEdge::kHinged;
  p.hinge_stiffness = 0.5;
  const ChordwiseBeam beam(p);
  const Real P = 0.1;
  const StaticDeflection s = beam.static_deflection({}, P);
  EXPECT_NEAR(s.slope.front(), P / 0.5, 1e-12);
  EXPECT_NEAR(s.deflection.back(), P / 0.5 + P / (3 * 2.0), 1e-12);
  p.hinge_stiffness = 0;
  const ChordwiseBeam pin(p);
  EXPECT_THROW((void)pin.static_deflection({}, P), SimError);
}

// ---- natural frequencies ----

TEST(ChordwiseBeamModes, ClampedFreeFrequenciesConverge) {
  // omega_i = (k_i L)^2 sqrt(EI / (m L^4)), k L = 1.8751, 4.6941, 7.8548
  const Real m = 0.3, EI = 2, L = 1.2;
  const Real kl[3] = {kCantileverK1L, kCantileverK2L, kCantileverK3L};
  Real prev[3] = {1, 1, 1};
  for (int N : {2, 4, 8, 16, 32}) {
    const ChordwiseBeam beam(clamped(N, m, EI, L));
    const std::vector<Real> w = beam.natural_frequencies(3);
    for (int i = 0; i < 3; ++i) {
      const Real exact = kl[i] * kl[i] * std::sqrt(EI / (m * std::pow(L, 4)));
      const Real err = (w[static_cast<std::size_t>(i)] - exact) / exact;
      RecordProperty("N" + std::to_string(N) + "_mode" + std::to_string(i + 1) + "_rel_error",
                     sci(err));
      EXPECT_GT(err, -1e-12) << "consistent mass: frequencies converge from above";
      if (N >= 8 && prev[i] > 1e-9) { // fourth-order convergence (~16 per halving)
        EXPECT_LT(err, prev[i] / 10) << "N = " << N << ", mode " << i + 1;
      }
      prev[i] = err;
      if (N == 4 && i == 0) { // a modest element count already meets 0.5 %
        EXPECT_LT(err, 5e-3);
      }
      if (N == 16) {
        EXPECT_LT(err, 1e-4);
      }
    }
  }
}

TEST(ChordwiseBeamModes, FrequencyRatioHelpers) {
  // f / f1 from Pi0, Pi1 equals 2 pi / omega_1 of the discrete beam, and the dimensional form
  const Real pi0 = beam_pi0(1000 / 1.225, 1.5e-3, 0.244);
  const Real pi1 = beam_pi1(6e8, 1.5e-3, 1.225, kPi * 218 * 0.8e-3 / 0.244);
  const ChordwiseBeam beam(clamped(16, pi0, pi1));
  const Real w1 = beam.natural_frequencies(1)[0];
  EXPECT_NEAR(frequency_ratio(pi0, pi1) / (2 * kPi / w1), 1.0, 1e-5);
  const Real f1 = cantilever_first_frequency_hz(6e8, 1.5e-3 * 0.8e-3, 1000, 0.8e-3);
  EXPECT_NEAR(frequency_ratio(pi0, pi1), 218 / f1, 1e-9);
  EXPECT_NEAR(beam_pi1_as_printed(6e8, 1.5e-3, 1.225, 2.0) / beam_pi1(6e8, 1.5e-3, 1.225, 2.0),
              1 / (1.5e-3 * 1.5e-3), 1e-6);
  EXPECT_NEAR(reduced_frequency(218, 0.8e-3, kPi * 218 * 0.8e-3 / 0.244), 0.244, 1e-12);
}

TEST(ChordwiseBeamModes, PinnedFreeHasRigidModeAndSpringLiftsIt) {
  // pinned-free: omega_1 = 0 (rigid rotation), then (k L)^2 sqrt(EI / m L^4) with
  // tan kL = tanh kL: kL = 3.9266023120, 7.0685827500
  BeamParams p = clamped(24, 1, 1);
  p.leading_edge = LeadingEdge::kHinged;
  const std::vector<Real> w = ChordwiseBeam(p).natural_frequencies(3);
  EXPECT_LT(w[0], 1e-6 * w[1]);
  EXPECT_NEAR(w[1] / (3.9266023120 * 3.9266023120), 1.0, 1e-5);
  EXPECT_NEAR(w[2] / (7.0685827500 * 7.0685827500), 1.0, 1e-4);
  p.hinge_stiffness = 1e-3;
  const std::vector<Real> ws = ChordwiseBeam(p).natural_frequencies(1);
  // a soft spring: rigid rotation of a rod, omega^2 = k / (m L^3 / 3)
  EXPECT_NEAR(ws[0] / std::sqrt(1e-3 * 3), 1.0, 1e-3);
}

// ---- dynamics ----

TEST(ChordwiseBeamDynamics, FreeVibrationConservesEnergyAndMatchesPeriod) {
  // released at rest in the first mode shape, no load: 50 periods at 200 steps per period
  const int N = 16;
  ChordwiseBeam beam(clamped(N, 0.02, 0.5));
  beam.set_state(beam.mode_shape(0), {}, DriveState{}, {});
  const Real w1 = beam.natural_frequencies(1)[0], T1 = 2 * kPi / w1;
  const int per_period = 200, periods = 50;
  const Real dt = T1 / per_period;
  const Real e0 = beam.total_energy();
  ASSERT_GT(e0, 0);
  Real worst = 0, prev_v = beam.trailing_edge_deflection();
  std::vector<Real> up_crossings;
  for (int k = 1; k <= per_period * periods; ++k) {
    beam.step(dt, DriveState{}, {});
    worst = std::max(worst, std::abs(beam.total_energy() - e0) / e0);
    const Real v = beam.trailing_edge_deflection();
    if (prev_v < 0 && v >= 0) // linear interpolation of the upward zero crossing
      up_crossings.push_back(beam.time() - dt * v / (v - prev_v));
    prev_v = v;
  }
  RecordProperty("energy_drift_50_periods", sci(worst));
  EXPECT_LT(worst, 1e-10);
  ASSERT_EQ(up_crossings.size(), 50u);
  const Real period =
      (up_crossings.back() - up_crossings.front()) / static_cast<Real>(up_crossings.size() - 1);
  // Newmark average acceleration lengthens the period by (omega dt)^2 / 12 (8.2e-5 here);
  // the FE frequency itself is 1.3e-7 from the continuum
  const Real theory = std::pow(2 * kPi / per_period, 2) / 12;
  RecordProperty("period_error", sci(period / T1 - 1));
  EXPECT_NEAR((period / T1 - 1) / theory, 1.0, 0.02);
  // the amplitude stays that of the mode
  EXPECT_NEAR(beam.trailing_edge_deflection() / beam.mode_shape(0)[2 * N], 1.0, 1e-3);
}

TEST(ChordwiseBeamModes, ModeShapesAreMassOrthogonal) {
  ChordwiseBeam beam(clamped(12, 0.3, 2));
  const std::vector<Real> m1 = beam.mode_shape(0), m2 = beam.mode_shape(1);
  EXPECT_NEAR(m1[2 * 12], 1.0, 1e-12); // the cantilever's largest deflection is at the tip
  // cantilever mode 2: a node near x = 0.783 L
  int sign_changes = 0;
  for (int i = 1; i <= 12; ++i)
    if (m2[2 * static_cast<std::size_t>(i)] * m2[2 * static_cast<std::size_t>(i - 1)] < 0)
      ++sign_changes;
  EXPECT_EQ(sign_changes, 1);
  // released in mode 2, the trailing edge swings to the opposite extreme in half its period
  beam.set_state(m2, {}, DriveState{}, {});
  const Real w2 = beam.natural_frequencies(2)[1];
  const int steps = 400;
  for (int k = 0; k < steps / 2; ++k) // half a period of mode 2
    beam.step(kPi / w2 / (steps / 2), DriveState{}, {});
  EXPECT_NEAR(beam.trailing_edge_deflection(), -1.0 * m2[2 * 12], 1e-3);
  EXPECT_THROW((void)beam.mode_shape(-1), SimError);
}

DriveState plunge_pitch(Real tau, Real H, Real A) {
  // h = H sin(2 pi tau), theta = A sin(2 pi tau + 1)
  const Real w = 2 * kPi;
  DriveState d;
  d.h = H * std::sin(w * tau);
  d.dh = H * w * std::cos(w * tau);
  d.d2h = -H * w * w * std::sin(w * tau);
  d.theta = A * std::sin(w * tau + 1);
  d.dtheta = A * w * std::cos(w * tau + 1);
  d.d2theta = -A * w * w * std::sin(w * tau + 1);
  return d;
}

void fill_load(const ChordwiseBeam &b, Real tau, std::vector<Real> &q) {
  for (int i = 0; i < b.node_count(); ++i)
    q[static_cast<std::size_t>(i)] =
        0.05 * std::cos(2 * kPi * tau) * (1 - 0.5 * b.node_position(i));
}

TEST(ChordwiseBeamDynamics, EnergyBalanceWithDriveLoadAndDamping) {
  // total energy change = work of the loads + work of the drive's inertial load - damping
  for (const bool damped : {false, true}) {
    SCOPED_TRACE(damped ? "Rayleigh damping" : "undamped");
    BeamParams p = clamped(12, 0.01, 0.02);
    if (damped) {
      p.rayleigh_mass = 0.3;
      p.rayleigh_stiffness = 1e-3;
    }
    ChordwiseBeam beam(p);
    std::vector<Real> q(static_cast<std::size_t>(beam.node_count()));
    fill_load(beam, 0, q);
    beam.set_state({}, {}, plunge_pitch(0, 0.6, 0.4), q, 0.002);
    const Real dt = 1.0 / 400;
    Real scale = 0, worst = 0;
    for (int k = 1; k <= 1200; ++k) {
      const Real tau = k * dt;
      fill_load(beam, tau, q);
      beam.step(dt, plunge_pitch(tau, 0.6, 0.4), q, 0.002 * std::cos(2 * kPi * tau));
      scale = std::max(scale, beam.total_energy());
      const Real balance = beam.total_energy() - beam.initial_energy() - beam.load_work() -
                           beam.drive_work() + beam.dissipation();
      ASSERT_LT(std::abs(balance), 1e-11 * scale) << "step " << k;
      worst = std::max(worst, std::abs(balance) / scale);
    }
    RecordProperty(damped ? "balance_residual_damped" : "balance_residual_undamped", sci(worst));
    EXPECT_GT(std::abs(beam.drive_work()), 0);
    EXPECT_GT(std::abs(beam.load_work()), 0);
    if (damped)
      EXPECT_GT(beam.dissipation(), 0);
    else
      EXPECT_EQ(beam.dissipation(), 0);
  }
}

struct RigidErrors {
  Real position = 0, shear = 0, moment = 0, deflection = 0;
};

// a stiff chord (Pi1 = 1e7) driven by plunge and pitch for two cycles, after `skip` steps
RigidErrors rigid_run(Real spectral_radius, bool quasi_static_start, int skip) {
  const Real pi0 = 0.05, L = 1;
  BeamParams p = clamped(8, pi0, 1e7);
  p.spectral_radius = spectral_radius;
  ChordwiseBeam beam(p);
  if (quasi_static_start)
    beam.set_quasi_static_state(plunge_pitch(0, 0.5, 0.6), {});
  else
    beam.set_state({}, {}, plunge_pitch(0, 0.5, 0.6), {});
  const Real dt = 1.0 / 200;
  RigidErrors e;
  for (int k = 1; k <= 400; ++k) {
    const DriveState d = plunge_pitch(k * dt, 0.5, 0.6);
    beam.step(dt, d, {});
    if (k <= skip)
      continue;
    const Eigen::Vector2d te = beam.absolute_position(beam.node_count() - 1);
    const Eigen::Vector2d rigid(L * std::cos(d.theta), d.h + L * std::sin(d.theta));
    e.position = std::max(e.position, (te - rigid).norm());
    const Real a0 = d.d2h * std::cos(d.theta), a1 = d.d2theta;
    const BeamReaction r = beam.leading_edge_reaction();
    e.shear = std::max(e.shear, std::abs(r.shear - pi0 * (L * a0 + L * L / 2 * a1)));
    e.moment = std::max(e.moment, std::abs(r.moment - pi0 * (L * L / 2 * a0 + L * L * L / 3 * a1)));
    e.deflection = std::max(e.deflection, std::abs(beam.trailing_edge_deflection()));
  }
  return e;
}

TEST(ChordwiseBeamDynamics, RigidLimitFollowsLeadingEdge) {
  // a very stiff chord follows the prescribed plunge and pitch; the leading edge supplies the
  // rigid body's inertial force and moment, Pi0 int a_rig dx and Pi0 int x a_rig dx (scale of
  // both: Pi0 (2 pi)^2 0.5 ~ 1)
  for (const auto &[rho, quasi_static, skip] :
       {std::tuple{1.0, true, 0}, std::tuple{0.0, false, 2}}) {
    SCOPED_TRACE(quasi_static ? "Newmark, quasi-static start" : "rho_inf = 0, start at rest");
    const RigidErrors e = rigid_run(rho, quasi_static, skip);
    RecordProperty(std::string(quasi_static ? "newmark" : "galpha0") + "_rigid_shear_error",
                   sci(e.shear));
    EXPECT_LT(e.position, 1e-6);
    EXPECT_LT(e.deflection, 1e-6);
    EXPECT_LT(e.shear, 5e-4); // measured 1.0e-4 (Newmark), 1.4e-5 (rho_inf = 0)
    EXPECT_LT(e.moment, 5e-4);
  }
  // from rest without numerical damping the stiff chord rings at its highest modes: the
  // reaction is off by the full inertial load (why set_quasi_static_state exists)
  EXPECT_GT(rigid_run(1.0, false, 0).shear, 0.1);
}

TEST(ChordwiseBeamDynamics, StaticReactionBalancesLoad) {
  // clamped, uniform load q, at rest: the support pushes -q L and turns -q L^2 / 2
  ChordwiseBeam beam(clamped(10, 1, 3));
  const std::vector<Real> q = uniform(beam, 0.4);
  beam.set_state(dofs_of(beam.static_deflection(q)), {}, DriveState{}, q);
  EXPECT_NEAR(beam.leading_edge_reaction().shear, -0.4, 1e-12);
  EXPECT_NEAR(beam.leading_edge_reaction().moment, -0.2, 1e-12);
  for (int i = 0; i < beam.node_count(); ++i)
    EXPECT_NEAR(beam.acceleration(i), 0, 1e-9);
}

TEST(ChordwiseBeamDynamics, GeneralizedAlphaDampsOnlyHighModes) {
  // rho_inf < 1: energy decays slowly for the resolved first mode, the rule stays stable;
  // rho_inf = 1 keeps it
  for (const Real rho : {1.0, 0.6}) {
    BeamParams p = clamped(16, 0.02, 0.5);
    p.spectral_radius = rho;
    ChordwiseBeam beam(p);
    beam.set_state(dofs_of(beam.static_deflection({}, 0.01)), {}, DriveState{}, {});
    const Real T1 = 2 * kPi / beam.natural_frequencies(1)[0], dt = T1 / 100;
    const Real e0 = beam.total_energy();
    for (int k = 0; k < 1000; ++k)
      beam.step(dt, DriveState{}, {});
    const Real ratio = beam.total_energy() / e0;
    RecordProperty("energy_ratio_10_periods_rho" + std::to_string(rho), sci(ratio));
    if (rho == 1.0) {
      EXPECT_NEAR(ratio, 1.0, 1e-11);
    } else {
      EXPECT_LT(ratio, 1.0);
      EXPECT_GT(ratio, 0.9); // mostly mode 1, which loses little at 100 steps per period
    }
  }
}

TEST(ChordwiseBeamDynamics, ChordLineAngleAndDerivatives) {
  ChordwiseBeam beam(clamped(8, 0.01, 0.05));
  std::vector<Real> u0(static_cast<std::size_t>(beam.dof_count()), 0.0),
      r0(static_cast<std::size_t>(beam.dof_count()), 0.0);
  const StaticDeflection s = beam.static_deflection({}, 0.02);
  for (int i = 0; i < beam.node_count(); ++i) {
    u0[2 * static_cast<std::size_t>(i)] = s.deflection[static_cast<std::size_t>(i)];
    r0[2 * static_cast<std::size_t>(i)] = 0.3 * s.deflection[static_cast<std::size_t>(i)];
  }
  beam.set_state(u0, r0, DriveState{}, {});
  const Jet a = beam.chord_line_angle();
  const Real v = beam.trailing_edge_deflection();
  EXPECT_NEAR(a.v, std::atan(v), 1e-15);
  EXPECT_NEAR(a.d1, 0.3 * v / (1 + v * v), 1e-14);
  // d2 against a forward difference of d1 over a tiny step
  const Real h = 1e-6;
  ChordwiseBeam b2 = beam;
  b2.step(h, DriveState{}, {});
  EXPECT_NEAR((b2.chord_line_angle().d1 - a.d1) / h, a.d2, 1e-4 * std::abs(a.d2) + 1e-9);
}

TEST(ChordwiseBeamStatic, FittedChordAngleOfTipLoad) {
  // v = P x^2 (3 - x) / (6 EI): 3 int x v dx = 0.275 P / EI exactly (the interpolant is cubic)
  ChordwiseBeam beam(clamped(7, 1, 0.8));
  const Real P = 0.05;
  beam.set_state(dofs_of(beam.static_deflection({}, P)), {}, DriveState{}, {}, P);
  EXPECT_NEAR(beam.fitted_chord_angle().v, std::atan(0.275 * P / 0.8), 1e-14);
  EXPECT_NEAR(beam.chord_line_angle().v, std::atan(P / (3 * 0.8)), 1e-14);
  EXPECT_NEAR(beam.fitted_chord_angle().d1, 0, 1e-14);
  // a rigid rotation of a hinged chord: both angles agree
  BeamParams p = clamped(5, 1, 1);
  p.leading_edge = LeadingEdge::kHinged;
  ChordwiseBeam pin(p);
  std::vector<Real> u(static_cast<std::size_t>(pin.dof_count())),
      r(static_cast<std::size_t>(pin.dof_count()));
  for (int i = 0; i < pin.node_count(); ++i) {
    u[2 * static_cast<std::size_t>(i)] = 0.1 * pin.node_position(i);
    u[2 * static_cast<std::size_t>(i) + 1] = 0.1;
    r[2 * static_cast<std::size_t>(i)] = -0.2 * pin.node_position(i);
    r[2 * static_cast<std::size_t>(i) + 1] = -0.2;
  }
  pin.set_state(u, r, DriveState{}, {});
  EXPECT_NEAR(pin.fitted_chord_angle().v, std::atan(0.1), 1e-14);
  EXPECT_NEAR(pin.fitted_chord_angle().d1, pin.chord_line_angle().d1, 1e-14);
}

// ---- validation and allocation ----

TEST(ChordwiseBeamInput, BadParametersThrowWithMessage) {
  auto expect_bad = [](BeamParams p, const std::string &needle) {
    try {
      ChordwiseBeam b(p);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const SimError &e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInvalidInput);
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  BeamParams p;
  p.elements = 0;
  expect_bad(p, "elements");
  p = BeamParams{};
  p.pi1 = -1;
  expect_bad(p, "Pi1");
  p = BeamParams{};
  p.pi0 = std::nan("");
  expect_bad(p, "Pi0");
  p = BeamParams{};
  p.length = 0;
  expect_bad(p, "length");
  p = BeamParams{};
  p.hinge_stiffness = 1; // clamped
  expect_bad(p, "hinged");
  p = BeamParams{};
  p.spectral_radius = 1.5;
  expect_bad(p, "spectral radius");
  p = BeamParams{};
  p.rayleigh_mass = -1;
  expect_bad(p, "Rayleigh");
  p = BeamParams{};
  p.dtau = 0;
  expect_bad(p, "time step");

  ChordwiseBeam beam(clamped(4));
  const std::vector<Real> wrong(3, 0.0);
  EXPECT_THROW(beam.step(0.01, DriveState{}, wrong), SimError);
  EXPECT_THROW(beam.step(-0.01, DriveState{}, {}), SimError);
  EXPECT_THROW((void)beam.natural_frequencies(0), SimError);
  EXPECT_THROW(beam.set_state(wrong, {}, DriveState{}, {}), SimError);
}

TEST(ChordwiseBeamNoAlloc, CountingIsActive) {
  AllocationCounter counter;
  auto a = std::make_unique<double>(1.0);
  std::vector<Real> v(10);
  const long long n = counter.stop();
  if (n == 0)
    FAIL() << "the allocation counter counts nothing: operator new is not replaced";
  EXPECT_EQ(n, 2);
}

TEST(ChordwiseBeamNoAlloc, StepDoesNotAllocate) {
  BeamParams p = clamped(32, 0.02, 0.1);
  p.rayleigh_mass = 0.1;
  p.spectral_radius = 0.8;
  p.dtau = 1e-3;
  ChordwiseBeam beam(p);
  std::vector<Real> q(static_cast<std::size_t>(beam.node_count()), 0.0);
  beam.set_state({}, {}, plunge_pitch(0, 0.5, 0.3), q);
  beam.step(1e-3, plunge_pitch(1e-3, 0.5, 0.3), q); // warm-up
  Real sink = 0;
  AllocationCounter counter;
  for (int k = 2; k < 500; ++k) {
    const Real tau = k * 1e-3;
    fill_load(beam, tau, q);
    beam.step(k == 300 ? 2e-3 : 1e-3, plunge_pitch(tau, 0.5, 0.3), q, 0.001); // re-factorises
    sink += beam.trailing_edge_deflection() + beam.total_energy() + beam.chord_line_angle().v +
            beam.fitted_chord_angle().d2 + beam.leading_edge_reaction().shear;
  }
  const long long n = counter.stop();
  EXPECT_TRUE(std::isfinite(sink));
  EXPECT_EQ(n, 0);
}

} // namespace
} // namespace wb
