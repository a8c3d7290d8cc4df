// Kernels of the spanwise cantilever (engine/structure/spanwise_bending.hpp, seed 002 eqs. 1-3,
// A9-A14): moments against closed forms, the stiffness fit, energy formulas on hand-computed
// inputs, convergence of the variable-EI beam, and the problems invalid input reports.
#include "structure/spanwise_bending.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace wb {
namespace {

// n equal blades tiling [0, L]
struct Tiling {
  std::vector<Real> r, w;
};
Tiling tiling(Real L, int n) {
  Tiling t;
  for (int j = 0; j < n; ++j) {
    t.r.push_back((j + 0.5) * L / n);
    t.w.push_back(L / n);
  }
  return t;
}

CantileverBlades beam_of(const Tiling &t, Real L, const SpanwiseStiffness &ei) {
  CantileverBlades b;
  b.length_m = L;
  b.r_m = t.r;
  b.width_m = t.w;
  for (std::size_t j = 0; j < t.r.size(); ++j) {
    b.chord_m.push_back(1e-3);
    b.thickness_m.push_back(1e-5);
    b.ei_Nm2.push_back(ei.ei_Nm2(t.r[j]));
    b.station_m.push_back(t.r[j] - 0.5 * t.w[j]);
  }
  return b;
}

bool mentions(const std::vector<Problem> &ps, const std::string &pointer, const std::string &word) {
  for (const auto &p : ps)
    if (p.pointer.find(pointer) != std::string::npos && p.message.find(word) != std::string::npos)
      return true;
  return false;
}

// --- seed 002 eq. A12 ------------------------------------------------------------------------

TEST(SpanwiseBending, UniformLoadMomentIsAnalyticEverywhere) {
  // a uniform line load q on a cantilever: M(r) = q (L - r)^2 / 2, also inside a blade
  const Real L = 8.42e-3, q = 0.2; // [m], [N/m]
  const Tiling t = tiling(L, 9);
  std::vector<Real> f(t.r.size());
  for (std::size_t j = 0; j < f.size(); ++j)
    f[j] = q * t.w[j];
  std::vector<Real> at, out;
  for (int i = 0; i <= 40; ++i)
    at.push_back(L * i / 40.0);
  out.resize(at.size());
  bending_moments_Nm(t.r, t.w, f, at, out);
  for (std::size_t i = 0; i < at.size(); ++i) {
    const Real exact = 0.5 * q * (L - at[i]) * (L - at[i]);
    EXPECT_NEAR(out[i], exact, 1e-14) << "r = " << at[i];
    EXPECT_NEAR(bending_moment_Nm(t.r, t.w, f, at[i]), exact, 1e-14);
  }
  EXPECT_NEAR(out.front(), 0.5 * q * L * L, 1e-15); // root moment q L^2 / 2
}

TEST(SpanwiseBending, PointLoadMomentIsForceTimesArm) {
  // a narrow blade at a carries F: M(r) = F (a - r) proximal to it, 0 beyond it
  const Real F = 1e-3, a = 6e-3, w = 1e-6;
  const std::vector<Real> r{a}, wd{w}, f{F};
  EXPECT_NEAR(bending_moment_Nm(r, wd, f, 0.0), F * a, 1e-18);
  EXPECT_NEAR(bending_moment_Nm(r, wd, f, 2e-3), F * (a - 2e-3), 1e-18);
  EXPECT_EQ(bending_moment_Nm(r, wd, f, 7e-3), 0.0);
  // superposition of two loads of opposite sign
  const std::vector<Real> r2{2e-3, 6e-3}, w2{w, w}, f2{-2e-3, 1e-3};
  EXPECT_NEAR(bending_moment_Nm(r2, w2, f2, 1e-3), -2e-3 * 1e-3 + 1e-3 * 5e-3, 1e-17);
}

TEST(SpanwiseBending, SweepMatchesDirectSumOnUnevenBlades) {
  // seed 002's blade table: centres not evenly spaced, blades overlap or leave gaps
  const std::vector<Real> r{0.47e-3, 1.40e-3, 2.34e-3, 3.27e-3, 4.21e-3,
                            5.21e-3, 6.08e-3, 7.02e-3, 7.95e-3};
  const std::vector<Real> w(9, 0.936e-3);
  std::vector<Real> f;
  for (int j = 0; j < 9; ++j)
    f.push_back(1e-4 * std::sin(1.0 + j)); // loads of both signs
  std::vector<Real> at, out;
  for (int i = 0; i <= 200; ++i)
    at.push_back(8.42e-3 * i / 200.0);
  out.resize(at.size());
  bending_moments_Nm(r, w, f, at, out);
  for (std::size_t i = 0; i < at.size(); ++i)
    EXPECT_NEAR(out[i], bending_moment_Nm(r, w, f, at[i]), 1e-18) << at[i];
}

// --- stiffness ---------------------------------------------------------------------------------

TEST(SpanwiseBending, LogisticFitValuesAtKnownRadii) {
  const SpanwiseStiffness ei = SpanwiseStiffness::calliphora_seed002();
  EXPECT_NEAR(ei.ei_Nm2(4.10e-3), 16.5e-9, 1e-20);                   // midpoint: half
  EXPECT_NEAR(ei.ei_Nm2(0), 33.0e-9 / (1 + std::exp(-6.97)), 1e-20); // 32.969 nN m^2
  EXPECT_NEAR(ei.ei_Nm2(0.47e-3) * 1e9, 32.931, 5e-4);               // root blade
  EXPECT_NEAR(ei.ei_Nm2(6.11e-3) * 1e9, 33.0 / (1 + std::exp(1.70 * 2.01)), 1e-9);
  EXPECT_NEAR(ei.ei_Nm2(8.42e-3) * 1e9, 33.0 / (1 + std::exp(7.344)), 1e-9); // tip: 0.0213
  EXPECT_TRUE(ei.problems(8.42e-3).empty());
  // Fig. 4H polynomial: peak 124 nN m^2 near 4.88 mm, negative at the root
  EXPECT_NEAR(seed002_combined_ei_Nm2(71.1 / (2 * 7.28) * 1e-3) * 1e9, 124.1, 0.1);
  EXPECT_LT(seed002_combined_ei_Nm2(0.47e-3), 0);
}

TEST(SpanwiseBending, StiffnessTableInterpolatesInLogAndClamps) {
  const SpanwiseStiffness t = SpanwiseStiffness::table({1e-3, 2e-3}, {10e-9, 1000e-9});
  EXPECT_NEAR(t.ei_Nm2(1.5e-3), 100e-9, 1e-18); // geometric mean halfway
  EXPECT_NEAR(t.ei_Nm2(0), 10e-9, 1e-20);
  EXPECT_NEAR(t.ei_Nm2(5e-3), 1000e-9, 1e-18);
  EXPECT_TRUE(t.problems(3e-3).empty());
  const SpanwiseStiffness f = SpanwiseStiffness::function([](Real r) { return 1e-8 * (1 + r); });
  EXPECT_DOUBLE_EQ(f.ei_Nm2(1.0), 2e-8);
}

TEST(SpanwiseBending, CombinedStiffnessOfUniformBeamIsItsEI) {
  const auto u = SpanwiseStiffness::function([](Real) { return 5e-9; });
  EXPECT_NEAR(combined_ei_Nm2(u, 4e-3), 5e-9, 1e-20);
  // a decreasing EI: the combined value lies between the extremes over [0, r]
  const SpanwiseStiffness ei = SpanwiseStiffness::calliphora_seed002();
  const Real c = combined_ei_Nm2(ei, 6e-3);
  EXPECT_LT(c, ei.ei_Nm2(0));
  EXPECT_GT(c, ei.ei_Nm2(6e-3));
  // A9 inverted: a point load at r deflects the fitted beam by F r^3 / (3 EI(0->r))
  const Real r = 6e-3, F = 1e-4;
  const Tiling t{{r - 0.5e-6}, {1e-6}}; // a narrow blade ending at r
  const std::vector<Real> f{F};
  const Real d = MomentAreaBeam(beam_of(t, r, ei), ei, 4000).solve(f).tip_deflection_m;
  EXPECT_NEAR(d, end_load_deflection_m(F, r, c), 2e-3 * d);
}

// --- seed 002 eqs. A10-A11
// -------------------------------------------------------------------------

TEST(SpanwiseBending, CantileverFormulas) {
  const Real F = 2e-4, L = 5e-3, EI = 3e-9;
  EXPECT_DOUBLE_EQ(end_load_deflection_m(F, L, EI), F * L * L * L / (3 * EI));
  // A11 at the load point is A10, and beyond it the beam continues straight
  EXPECT_DOUBLE_EQ(point_load_deflection_m(F, L, L, EI), end_load_deflection_m(F, L, EI));
  const Real a = 2e-3, x = 5e-3;
  const Real slope = F * a * a / (2 * EI);
  EXPECT_NEAR(point_load_deflection_m(F, a, x, EI),
              end_load_deflection_m(F, a, EI) + slope * (x - a), 1e-15);
  // Maxwell-Betti reciprocity: deflection at x from a load at a equals the converse
  EXPECT_NEAR(point_load_deflection_m(F, a, x, EI), point_load_deflection_m(F, x, a, EI), 1e-15);
  // a blade carrying its moment M as an end load M / w
  EXPECT_DOUBLE_EQ(blade_deflection_m(F * L, L, EI), end_load_deflection_m(F, L, EI));
  EXPECT_NEAR(tip_deflection_angle_deg(1.0, 1.0), 45.0, 1e-12);
}

TEST(SpanwiseBending, Seed002TipSumIsExactForOneEndLoadedBlade) {
  // one blade [0, L] with the end load F carries M(0) = F L: the A11 sum is F L^3 / (3 EI)
  const Real L = 8e-3, F = 1e-4;
  const auto u = SpanwiseStiffness::function([](Real) { return 4e-9; });
  const CantileverBlades b = beam_of(tiling(L, 1), L, u);
  const std::vector<Real> M{F * L};
  EXPECT_NEAR(tip_deflection_seed002_m(b, M), F * L * L * L / (3 * 4e-9), 1e-12);
}

// --- the moment-area beam
// --------------------------------------------------------------------------

TEST(SpanwiseBending, UniformBeamMatchesClosedForms) {
  // uniform load q, uniform EI: tip q L^4 / (8 EI), slope q L^3 / (6 EI), U = q^2 L^5 / (40 EI).
  // (For this case the two trapezoid errors of the double integration cancel at the tip, so
  // the convergence test is the variable-EI one below.)
  const Real L = 8.42e-3, q = 0.15, EI = 20e-9;
  const auto u = SpanwiseStiffness::function([EI](Real) { return EI; });
  const Tiling t = tiling(L, 9);
  std::vector<Real> f(9);
  for (std::size_t j = 0; j < 9; ++j)
    f[j] = q * t.w[j];
  const Real tip = q * L * L * L * L / (8 * EI);
  MomentAreaBeam beam(beam_of(t, L, u), u, 32);
  EXPECT_EQ(beam.intervals(), 288u);
  std::vector<Real> d(9);
  const auto res = beam.solve(f, d);
  EXPECT_NEAR(res.tip_deflection_m, tip, 1e-9 * tip);
  EXPECT_NEAR(res.tip_slope_rad, q * L * L * L / (6 * EI), 1e-4 * q * L * L * L / (6 * EI));
  const Real U = q * q * std::pow(L, 5) / (40 * EI);
  EXPECT_NEAR(res.strain_energy_J, U, 1e-4 * U);
  // deflection at the blade centres: q x^2 (6 L^2 - 4 L x + x^2) / (24 EI)
  for (std::size_t j = 0; j < 9; ++j) {
    const Real x = t.r[j];
    EXPECT_NEAR(d[j], q * x * x * (6 * L * L - 4 * L * x + x * x) / (24 * EI), 1e-4 * tip);
  }
}

TEST(SpanwiseBending, VariableStiffnessBeamConverges) {
  // EI(x) = EI0 exp(-x / lambda) under a uniform load q:
  // delta_tip = q / (2 EI0) e^a lambda^4 (6 - e^-a (a^3 + 3 a^2 + 6 a + 6)), a = L / lambda
  const Real L = 8.42e-3, lam = 1.5e-3, EI0 = 33e-9, q = 0.1;
  const auto ei = SpanwiseStiffness::function([=](Real x) { return EI0 * std::exp(-x / lam); });
  const Real a = L / lam;
  const Real exact = q / (2 * EI0) * std::exp(a) * std::pow(lam, 4) *
                     (6 - std::exp(-a) * (a * a * a + 3 * a * a + 6 * a + 6));
  const Tiling t = tiling(L, 9);
  std::vector<Real> f(9);
  for (std::size_t j = 0; j < 9; ++j)
    f[j] = q * t.w[j];
  std::vector<Real> err;
  for (int ppb : {4, 8, 16, 32, 64})
    err.push_back(
        std::abs(MomentAreaBeam(beam_of(t, L, ei), ei, ppb).solve(f).tip_deflection_m - exact) /
        exact);
  for (std::size_t i = 1; i < err.size(); ++i)
    EXPECT_LT(err[i], 0.3 * err[i - 1]) << i; // about 1/4 per halving
  EXPECT_LT(err.back(), 1e-4);
}

// --- seed 002 eqs. 1-3 and the powers
// ---------------------------------------------------------------

TEST(SpanwiseBending, EnergyFormulasOnHandComputedInputs) {
  // eq. 2: 1.5 x 2e-8 x (1e-4)^2 / (1e-3)^3 = 3e-7 J
  EXPECT_NEAR(elastic_potential_energy_J(2e-8, 1e-4, 1e-3), 3e-7, 1e-20);
  // eq. 3: 0.5 (2e-6)^2 / (1e-8 x 2e-3 x 1e-5) = 1e4 J/m^3
  EXPECT_NEAR(strain_energy_density_J_m3(2e-6, 1e-8, 2e-3, 1e-5), 1e4, 1e-9);
  // eq. 2 with eq. A10's blade deflection is the work of the end load, F delta / 2
  const Real M = 5.81e-6, w = 0.936e-3, EI = 32.93e-9;
  const Real d = blade_deflection_m(M, w, EI);
  EXPECT_NEAR(elastic_potential_energy_J(EI, d, w), 0.5 * (M / w) * d, 1e-18);
  EXPECT_NEAR(elastic_potential_energy_J(EI, d, w), M * M * w / (6 * EI), 1e-18);
  // eq. 1 and the Discussion's product: 0.8 x 228 nJ x 150 Hz = 27.36 uW, loss 6.84 uW
  EXPECT_DOUBLE_EQ(elastic_efficiency(0.8, 1.0), 0.8);
  EXPECT_NEAR(deformation_power_W(228e-9, 150, 0.8), 27.36e-6, 1e-12);
  EXPECT_NEAR(elastic_loss_power_W(228e-9, 150, 0.8), 6.84e-6, 1e-12);
  const std::vector<Real> F{1e-3, -2e-3}, v{2.0, 0.5};
  EXPECT_NEAR(blade_power_W(F, v), 1e-3, 1e-18);
}

TEST(SpanwiseBending, BladeThicknessFromMassAndArea) {
  Wing w;
  w.length_m = 1e-3;
  w.blades.push_back({0.5e-3, 1e-3, 2e-3, 0.25, 93e-9 * 2e-6 / 1.81e-6, 0});
  // seed 002: 93.0 ug over 1.81 mm^2 at 1200 kg/m^3 is 42.8 um; here the same areal density
  EXPECT_NEAR(blade_thickness_from_mass_m(w).front() * 1e6, 42.8, 0.05);
}

TEST(SpanwiseBending, TimeBins) {
  EXPECT_EQ(SpanwiseBins::bin_of(0.0, 10), 0);
  EXPECT_EQ(SpanwiseBins::bin_of(0.0999, 10), 0);
  EXPECT_EQ(SpanwiseBins::bin_of(0.1, 10), 1);
  EXPECT_EQ(SpanwiseBins::bin_of(0.9999, 10), 9);
  EXPECT_EQ(SpanwiseBins::bin_of(1.0, 10), 0);
  EXPECT_EQ(SpanwiseBins::bin_of(-0.05, 10), 9);
  SpanwiseBins b(2, 3);
  const std::vector<Real> x{1, 2, 3}, y{3, 4, 5};
  b.add(0, x);
  b.add(0, y);
  const auto m = b.means();
  EXPECT_EQ(m[0], 2);
  EXPECT_EQ(m[2], 4);
  EXPECT_EQ(m[3], 0); // empty bin
  EXPECT_EQ(b.weight(0), 2);
  b.add(1, x, 0.5);
  EXPECT_EQ(b.means()[3], 1);
}

// --- invalid input
// -----------------------------------------------------------------------------------

TEST(SpanwiseBending, InvalidStiffnessIsReported) {
  const auto bad_order = SpanwiseStiffness::table({2e-3, 1e-3}, {1e-9, 1e-9});
  EXPECT_TRUE(mentions(bad_order.problems(8e-3), "/stiffness/r_m/1", "increase"));
  const auto negative = SpanwiseStiffness::table({1e-3, 2e-3}, {1e-9, -1e-9});
  EXPECT_TRUE(mentions(negative.problems(8e-3), "/stiffness/ei_Nm2/1", "positive"));
  const auto sizes = SpanwiseStiffness::table({1e-3, 2e-3}, {1e-9});
  EXPECT_TRUE(mentions(sizes.problems(8e-3), "/stiffness/ei_Nm2", "2 radii but 1"));
  EXPECT_FALSE(SpanwiseStiffness::table({}, {}).problems(8e-3).empty());
  const auto zero = SpanwiseStiffness::function([](Real r) { return r < 4e-3 ? 1e-9 : 0.0; });
  EXPECT_TRUE(mentions(zero.problems(8e-3), "/stiffness", "positive and finite on [0, R]"));
  EXPECT_TRUE(mentions(SpanwiseStiffness::logistic(-1, 1.7, 4.1).problems(8e-3),
                       "/stiffness/ei_root_Nm2", "positive"));
}

TEST(SpanwiseBending, InvalidBeamIsReported) {
  const SpanwiseStiffness ei = SpanwiseStiffness::calliphora_seed002();
  const Real L = 8e-3;
  CantileverBlades b = beam_of(tiling(L, 4), L, ei);
  EXPECT_TRUE(cantilever_problems(b).empty());
  CantileverBlades out = b;
  out.r_m.back() += 1e-3; // past the tip
  EXPECT_TRUE(mentions(cantilever_problems(out), "/wing/blades/3/r_m", "outside the wing"));
  CantileverBlades order = b;
  std::swap(order.r_m[1], order.r_m[2]);
  EXPECT_TRUE(mentions(cantilever_problems(order), "/wing/blades/2/r_m", "increase"));
  CantileverBlades thin = b;
  thin.thickness_m[1] = 0;
  EXPECT_TRUE(mentions(cantilever_problems(thin), "/thickness_m/1", "positive"));
  CantileverBlades count = b;
  count.thickness_m.pop_back();
  EXPECT_TRUE(mentions(cantilever_problems(count), "/thickness_m", "3 entries for 4 blades"));
  CantileverBlades none;
  none.length_m = L;
  EXPECT_TRUE(mentions(cantilever_problems(none), "/wing/blades", "no blades"));
}

} // namespace
} // namespace wb
