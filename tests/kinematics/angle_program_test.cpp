// Stroke programs: analytic first and second derivatives against central finite differences
// for every program type, and the documented shape properties of each program.
#include "kinematics/angle_program.hpp"
#include "support/common.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace wb {
namespace {

using wbtest::kGolden;

Real frac1(Real x) { return x - std::floor(x); }

struct DerivCase {
  std::string name;
  AngleProgramPtr program;
  Real frequency_hz;
  Real d1_scale;              // typical |rate| [rad/s]
  Real d2_scale;              // typical |acceleration| [rad/s^2]
  std::vector<Real> joints{}; // phases (cycles, mod 1) where d2 is only continuous or jumps
};

// Compares analytic d1 (d2) with central differences of v (d1) at many times over two cycles
// (starting before t = 0, so the wrap-around of the phase is exercised). Step h = 1e-6 T:
// truncation ~ h^2 omega^2 / 6 ~ 1e-11 and round-off ~ 1e-16 / (h omega) ~ 1e-11 relative,
// far below the 1e-6 tolerance. Samples within 1e-5 cycles of a joint are skipped.
void check_derivatives(const DerivCase &c) {
  const Real T = 1 / c.frequency_hz, h = 1e-6 * T;
  const int n = 397;
  int checked = 0;
  for (int i = 0; i < n; ++i) {
    const Real t = (-0.5 + 2 * (static_cast<Real>(i) + kGolden) / n) * T;
    const Real ph = frac1(t / T);
    bool near_joint = false;
    for (Real j : c.joints) {
      const Real dist = std::abs(frac1(ph - j + 0.5) - 0.5);
      near_joint = near_joint || dist < 1e-5;
    }
    if (near_joint)
      continue;
    ++checked;
    const Jet a = c.program->eval(t), p = c.program->eval(t + h), m = c.program->eval(t - h);
    const Real fd1 = (p.v - m.v) / (2 * h), fd2 = (p.d1 - m.d1) / (2 * h);
    EXPECT_NEAR(a.d1, fd1, 1e-6 * std::max(std::abs(a.d1), c.d1_scale))
        << c.name << " d1 at t/T = " << t / T;
    EXPECT_NEAR(a.d2, fd2, 1e-6 * std::max(std::abs(a.d2), c.d2_scale))
        << c.name << " d2 at t/T = " << t / T;
  }
  EXPECT_GT(checked, n * 9 / 10) << c.name;
}

// value and slope continuous at the joints; the curvature too when c2 is set
void check_joints(const DerivCase &c, bool c2) {
  const Real T = 1 / c.frequency_hz, eps = 1e-9 * T;
  for (Real j : c.joints) {
    for (int cycle : {0, 1}) {
      const Real t = (j + cycle) * T;
      const Jet l = c.program->eval(t - eps), r = c.program->eval(t + eps);
      EXPECT_NEAR(l.v, r.v, 1e-6) << c.name << " v at joint " << j;
      EXPECT_NEAR(l.d1, r.d1, 1e-6 * c.d1_scale) << c.name << " d1 at joint " << j;
      if (c2) {
        EXPECT_NEAR(l.d2, r.d2, 1e-6 * c.d2_scale) << c.name << " d2 at joint " << j;
      }
    }
  }
}

AngleProgramPtr fourier3(Real f) {
  return std::make_shared<FourierProgram>(f, 0.1, std::vector<Real>{0.8, 0.1, -0.05},
                                          std::vector<Real>{0.2, -0.07, 0.03}, 0.13);
}

std::vector<Real> triangle_joints(Real d, Real phase) {
  return {frac1(d / 2 - phase), frac1(0.5 - d / 2 - phase), frac1(0.5 + d / 2 - phase),
          frac1(1 - d / 2 - phase)};
}
std::vector<Real> flip_joints(Real dr, Real adv) {
  // tau = f t - adv + dr/2 in {0, dr, 1/2, 1/2 + dr}
  return {frac1(adv - dr / 2), frac1(adv + dr / 2), frac1(0.5 + adv - dr / 2),
          frac1(0.5 + adv + dr / 2)};
}

// ---------------------------------------------------------------- derivatives, all types

TEST(AngleProgramDerivatives, Constant) {
  const auto p = std::make_shared<ConstantProgram>(0.37);
  check_derivatives({"constant", p, 25.0, 1.0, 1.0});
  const Jet j = p->eval(0.123);
  EXPECT_EQ(j.v, 0.37);
  EXPECT_EQ(j.d1, 0.0);
  EXPECT_EQ(j.d2, 0.0);
}

TEST(AngleProgramDerivatives, Fourier3Harmonics) {
  const Real f = 25, w = 2 * kPi * f;
  // sum over harmonics of |coefficient| (k w)^n
  const Real s1 = w * (0.82 + 2 * 0.17 + 3 * 0.08), s2 = w * w * (0.82 + 4 * 0.17 + 9 * 0.08);
  check_derivatives({"fourier3", fourier3(f), f, s1, s2});
}

TEST(AngleProgramDerivatives, AsinCos) {
  const Real f = 30, w = 2 * kPi * f, Z = 1.1;
  for (Real K : {0.01, 0.9}) {
    const auto p = std::make_shared<AsinCosProgram>(f, Z, K, 0.2, 0.07);
    check_derivatives({"asincos K=" + std::to_string(K), p, f, Z * w, Z * w * w});
  }
}

TEST(AngleProgramDerivatives, SmoothedTriangle) {
  const Real f = 200, amp = 2.4, phase = 0.1;
  for (Real d : {0.05, 0.1, 0.25, 0.4, 0.5}) {
    const auto p = std::make_shared<SmoothedTriangleProgram>(f, amp, 0.2, d, phase);
    const Real V = p->peak_rate_rad_s();
    const DerivCase c{"triangle d=" + std::to_string(d), p, f, V, V * kPi * f / d,
                      triangle_joints(d, phase)};
    check_derivatives(c);
    check_joints(c, true); // C2: the acceleration vanishes at the joins
  }
}

TEST(AngleProgramDerivatives, Flip) {
  const Real f = 200, down = 0.7, up = 2.4;
  struct P {
    Real dr, adv;
  };
  for (const P &q : {P{0.2, 0.0}, P{0.5, 0.0}, P{0.2, -0.05}, P{0.3, -0.1}, P{0.25, 0.04}}) {
    const auto p = std::make_shared<FlipProgram>(f, down, up, q.dr, q.adv);
    const Real D = std::abs(up - down), rate = f / q.dr;
    const DerivCase c{"flip dr=" + std::to_string(q.dr) + " adv=" + std::to_string(q.adv),
                      p,
                      f,
                      2 * D * rate,
                      2 * kPi * D * rate * rate,
                      flip_joints(q.dr, q.adv)};
    check_derivatives(c);
    check_joints(c, true); // the smooth step is C2
  }
}

TEST(AngleProgramDerivatives, Tabulated) {
  const Real f = 40, w = 2 * kPi * f;
  std::vector<Real> ph, val;
  for (int i = 0; i < 48; ++i) {
    // non-uniform knots in [0, 1)
    const Real x = (static_cast<Real>(i) + 0.3 * std::sin(static_cast<Real>(i))) / 48 + 0.01;
    ph.push_back(x);
    val.push_back(0.9 * std::cos(2 * kPi * x) + 0.2 * std::sin(4 * kPi * x) + 0.1);
  }
  const auto p = std::make_shared<TabulatedProgram>(f, ph, val);
  check_derivatives({"tabulated", p, f, 1.3 * w, 1.7 * w * w, ph});
  // the tabulated values are reproduced at the knots (phase = f t)
  for (std::size_t i = 0; i < ph.size(); ++i)
    EXPECT_NEAR(p->eval(ph[i] / f).v, val[i], 1e-12);
  for (std::size_t i = 0; i < ph.size(); i += 7)
    EXPECT_NEAR(p->eval((ph[i] + 3) / f).v, val[i], 1e-10);
}

TEST(AngleProgramDerivatives, Affine) {
  const Real f = 25, w = 2 * kPi * f;
  const auto base = fourier3(f);
  const auto p = std::make_shared<AffineProgram>(base, -1.5, deg(90));
  check_derivatives({"affine", p, f, 1.5 * 1.4 * w, 1.5 * 2.3 * w * w});
  for (Real t : {0.0, 0.0071, 0.031}) {
    const Jet b = base->eval(t), a = p->eval(t);
    EXPECT_DOUBLE_EQ(a.v, -1.5 * b.v + deg(90));
    EXPECT_DOUBLE_EQ(a.d1, -1.5 * b.d1);
    EXPECT_DOUBLE_EQ(a.d2, -1.5 * b.d2);
  }
}

TEST(AngleProgramDerivatives, PsiAdd) {
  const Real f = 25, w = 2 * kPi * f, a = deg(12);
  for (Real dt : {1.0 / 16, 0.25}) {
    for (Real sign : {1.0, -1.0}) {
      const auto p = std::make_shared<PsiAddProgram>(fourier3(f), f, a, dt, sign);
      check_derivatives({"psiadd dt=" + std::to_string(dt) + " sign=" + std::to_string(sign),
                         p,
                         f,
                         1.4 * w + 4 * a * w,
                         2.3 * w * w + 32 * a * w * w,
                         {frac1(0.375 + dt), frac1(0.875 + dt)}});
    }
  }
}

// ---------------------------------------------------------------- Fourier

TEST(FourierProgram, MatchesDirectEvaluation) {
  const Real f = 25, x0 = 0.1, phase = 0.13;
  const std::vector<Real> c{0.8, 0.1, -0.05}, s{0.2, -0.07, 0.03};
  const auto p = fourier3(f);
  for (int i = 0; i < 50; ++i) {
    const Real t = (static_cast<Real>(i) * 0.731 - 10) / f; // many cycles, negative times too
    Real v = x0, d1 = 0, d2 = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      const Real kw = 2 * kPi * f * static_cast<Real>(k + 1);
      const Real th = static_cast<Real>(k + 1) * 2 * kPi * (f * t + phase);
      v += c[k] * std::cos(th) + s[k] * std::sin(th);
      d1 += kw * (-c[k] * std::sin(th) + s[k] * std::cos(th));
      d2 += -kw * kw * (c[k] * std::cos(th) + s[k] * std::sin(th));
    }
    const Jet j = p->eval(t);
    EXPECT_NEAR(j.v, v, 1e-12);
    EXPECT_NEAR(j.d1, d1, 1e-12 * 157 * 3);
    EXPECT_NEAR(j.d2, d2, 1e-12 * 24674 * 9);
  }
}

TEST(FourierProgram, UnequalCoefficientListsArePadded) {
  const Real f = 10;
  const FourierProgram a(f, 0, {0.5}, {0.0, 0.0, 0.2});
  const FourierProgram b(f, 0, {0.5, 0.0, 0.0}, {0.0, 0.0, 0.2});
  const FourierProgram only_sin(f, 0, {}, {0.3});
  for (Real t : {0.0, 0.013, 0.041}) {
    EXPECT_NEAR(a.eval(t).v, b.eval(t).v, 1e-14);
    EXPECT_NEAR(a.eval(t).d2, b.eval(t).d2, 1e-9);
    EXPECT_NEAR(only_sin.eval(t).v, 0.3 * std::sin(2 * kPi * f * t), 1e-14);
  }
}

// ---------------------------------------------------------------- AsinCos

TEST(AsinCosProgram, ValueAtZeroIsAmplitudePlusOffset) {
  for (Real K : {0.01, 0.5, 0.9, 0.999}) {
    const AsinCosProgram p(30, 1.1, K, 0.2);
    EXPECT_NEAR(p.eval(0).v, 1.1 + 0.2, 1e-12) << K;
    EXPECT_NEAR(p.eval(1.0 / 60).v, 0.2 - 1.1, 1e-12) << K; // half cycle: minimum
    EXPECT_NEAR(p.eval(1.0 / 120).v, 0.2, 1e-12) << K;      // quarter cycle: offset
  }
}

TEST(AsinCosProgram, SmallKApproachesCosine) {
  const Real f = 30, Z = 1.1, off = 0.2, phase = 0.07, w = 2 * kPi * f;
  auto max_err = [&](Real K) {
    const AsinCosProgram p(f, Z, K, off, phase);
    Real e = 0;
    for (int i = 0; i < 200; ++i) {
      const Real t = (static_cast<Real>(i) + kGolden) / (200 * f);
      const Real th = w * t + 2 * kPi * phase;
      const Jet j = p.eval(t);
      e = std::max(e, std::abs(j.v - (Z * std::cos(th) + off)));
      e = std::max(e, std::abs(j.d1 + Z * w * std::sin(th)) / w);
      e = std::max(e, std::abs(j.d2 + Z * w * w * std::cos(th)) / (w * w));
    }
    return e;
  };
  // asin(K c) / asin(K) = c + K^2 (c^3 - c) / 6 + O(K^4): the error is Z K^2 / 6 times
  // g = c^3 - c or its theta derivatives, max |g''| = max |c (7 - 9 c^2)| = 2.38, so the
  // normalised error stays below ~0.4 Z K^2 (quadratic convergence to the cosine)
  EXPECT_LT(max_err(0.01), 0.42 * Z * 0.01 * 0.01);
  EXPECT_LT(max_err(1e-3), 0.42 * Z * 1e-3 * 1e-3);
  EXPECT_GT(max_err(0.9), 0.05); // a large K is visibly not a cosine
}

TEST(AsinCosProgram, RejectsKOutsideUnitInterval) {
  EXPECT_THROW(AsinCosProgram(30, 1, 0.0, 0), std::invalid_argument);
  EXPECT_THROW(AsinCosProgram(30, 1, 1.0, 0), std::invalid_argument);
  EXPECT_THROW(AsinCosProgram(30, 1, -0.5, 0), std::invalid_argument);
  EXPECT_THROW(AsinCosProgram(30, 1, 1.5, 0), std::invalid_argument);
}

// ---------------------------------------------------------------- SmoothedTriangle

TEST(SmoothedTriangleProgram, AmplitudeMeanAndReversals) {
  const Real f = 200, T = 1 / f, amp = 2.4, mean = 0.2;
  for (Real d : {0.05, 0.1, 0.25, 0.4, 0.5}) {
    const SmoothedTriangleProgram p(f, amp, mean, d);
    Real lo = 1e9, hi = -1e9;
    const int n = 4000; // includes t = 0 and t = T/2 exactly
    for (int i = 0; i < n; ++i) {
      const Real v = p.eval(static_cast<Real>(i) * T / n).v;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    EXPECT_NEAR(hi - lo, amp, 1e-12) << d;
    EXPECT_NEAR(lo, mean - amp / 2, 1e-12) << d;
    EXPECT_NEAR(hi, mean + amp / 2, 1e-12) << d;
    const Jet j0 = p.eval(0), jh = p.eval(T / 2);
    EXPECT_NEAR(j0.v, mean - amp / 2, 1e-12) << d;
    EXPECT_NEAR(jh.v, mean + amp / 2, 1e-12) << d;
    EXPECT_NEAR(j0.d1, 0, 1e-9) << d;
    EXPECT_NEAR(jh.d1, 0, 1e-9) << d;
    // downstroke (phi increasing) in the first half cycle, upstroke in the second
    EXPECT_GT(p.eval(0.25 * T).d1, 0) << d;
    EXPECT_LT(p.eval(0.75 * T).d1, 0) << d;
  }
}

TEST(SmoothedTriangleProgram, PeakRateAndAcceleration) {
  const Real f = 200, T = 1 / f, amp = 2.4;
  for (Real d : {0.05, 0.1, 0.25, 0.4, 0.5}) {
    const SmoothedTriangleProgram p(f, amp, 0.0, d, 0.0);
    const Real V = amp * f / (0.5 - d + 2 * d / kPi);
    EXPECT_NEAR(p.peak_rate_rad_s(), V, 1e-9 * V) << d;
    Real vmax = 0, amax = 0;
    const int n = 4000; // includes the mid-stroke and reversal instants
    for (int i = 0; i < n; ++i) {
      const Jet j = p.eval((static_cast<Real>(i) + 0.5) * T / n);
      vmax = std::max(vmax, std::abs(j.d1));
      amax = std::max(amax, std::abs(j.d2));
    }
    EXPECT_NEAR(vmax, V, 1e-6 * V) << d;
    EXPECT_NEAR(amax, V * kPi * f / d, 1e-3 * V * kPi * f / d) << d;
    EXPECT_NEAR(p.eval(0.25 * T).d1, V, 1e-9 * V) << d;  // mid downstroke
    EXPECT_NEAR(p.eval(0.75 * T).d1, -V, 1e-9 * V) << d; // mid upstroke
  }
}

TEST(SmoothedTriangleProgram, HalfCycleReversalIsSinusoid) {
  const Real f = 200, w = 2 * kPi * f, amp = 2.4, mean = 0.3;
  const SmoothedTriangleProgram p(f, amp, mean, 0.5);
  for (int i = 0; i < 300; ++i) {
    const Real t = (static_cast<Real>(i) + kGolden) / (100 * f) - 1 / f;
    const Jet j = p.eval(t);
    EXPECT_NEAR(j.v, mean - amp / 2 * std::cos(w * t), 1e-12);
    EXPECT_NEAR(j.d1, amp / 2 * w * std::sin(w * t), 1e-9 * amp * w);
    EXPECT_NEAR(j.d2, amp / 2 * w * w * std::cos(w * t), 1e-9 * amp * w * w);
  }
}

TEST(SmoothedTriangleProgram, PhaseShiftsTime) {
  const Real f = 200, T = 1 / f;
  const SmoothedTriangleProgram a(f, 2.0, 0.1, 0.2, 0.15), b(f, 2.0, 0.1, 0.2, 0.0);
  for (int i = 0; i < 50; ++i) {
    const Real t = (static_cast<Real>(i) + kGolden) * T / 25;
    EXPECT_NEAR(a.eval(t).v, b.eval(t + 0.15 * T).v, 1e-10);
    EXPECT_NEAR(a.eval(t).d1, b.eval(t + 0.15 * T).d1, 1e-6);
  }
}

TEST(SmoothedTriangleProgram, RejectsBadReversalDuration) {
  EXPECT_THROW(SmoothedTriangleProgram(200, 2, 0, 0.0), std::invalid_argument);
  EXPECT_THROW(SmoothedTriangleProgram(200, 2, 0, -0.1), std::invalid_argument);
  EXPECT_THROW(SmoothedTriangleProgram(200, 2, 0, 0.51), std::invalid_argument);
  EXPECT_NO_THROW(SmoothedTriangleProgram(200, 2, 0, 0.5));
}

// ---------------------------------------------------------------- Flip

TEST(FlipProgram, HoldsDownAndUpAtMidStroke) {
  const Real f = 200, T = 1 / f, down = deg(40), up = deg(140);
  for (Real adv : {0.0, -0.05, 0.05}) {
    const FlipProgram p(f, down, up, 0.2, adv);
    for (int k : {0, 1, -2}) {
      const Jet jd = p.eval((0.25 + k) * T), ju = p.eval((0.75 + k) * T);
      EXPECT_DOUBLE_EQ(jd.v, down) << adv;
      EXPECT_DOUBLE_EQ(ju.v, up) << adv;
      EXPECT_EQ(jd.d1, 0.0);
      EXPECT_EQ(ju.d2, 0.0);
    }
  }
}

TEST(FlipProgram, SymmetricFlipPassesMidpointAtReversals) {
  const Real f = 200, T = 1 / f, down = deg(40), up = deg(140), dr = 0.2;
  const FlipProgram p(f, down, up, dr);
  const Real mid = (down + up) / 2, peak = (down - up) * 2 * f / dr;
  EXPECT_NEAR(p.eval(0).v, mid, 1e-12);
  EXPECT_NEAR(p.eval(T / 2).v, mid, 1e-12);
  EXPECT_NEAR(p.eval(0).d1, peak, 1e-9 * std::abs(peak)); // fastest at mid flip
  EXPECT_NEAR(p.eval(T / 2).d1, -peak, 1e-9 * std::abs(peak));
  // the flip starts dr/2 before and ends dr/2 after the reversal
  EXPECT_NEAR(p.eval(-dr / 2 * T).v, up, 1e-12);
  EXPECT_NEAR(p.eval(dr / 2 * T).v, down, 1e-12);
  EXPECT_NEAR(p.eval((0.5 + dr / 2) * T).v, up, 1e-12);
  // antisymmetric about the reversal
  for (Real x : {0.013, 0.05, 0.08})
    EXPECT_NEAR(p.eval(x * T).v - mid, mid - p.eval(-x * T).v, 1e-12);
}

TEST(FlipProgram, NegativeAdvanceRotatesEarlier) {
  const Real f = 200, T = 1 / f, down = deg(40), up = deg(140), dr = 0.2, adv = -0.05;
  const FlipProgram sym(f, down, up, dr), early(f, down, up, dr, adv);
  const Real mid = (down + up) / 2;
  EXPECT_NEAR(early.eval(adv * T).v, mid, 1e-12);
  EXPECT_NEAR(early.eval((0.5 + adv) * T).v, mid, 1e-12);
  // at the reversal itself the advanced wing has already rotated past the midpoint
  EXPECT_LT(early.eval(0).v, mid); // heading towards down (< up)
  EXPECT_GT(early.eval(0).v, down);
  EXPECT_GT(early.eval(T / 2).v, mid);
  for (int i = 0; i < 60; ++i) {
    const Real t = (static_cast<Real>(i) + kGolden) * T / 30;
    EXPECT_NEAR(early.eval(t).v, sym.eval(t - adv * T).v, 1e-10) << t / T;
    EXPECT_NEAR(early.eval(t).d1, sym.eval(t - adv * T).d1, 1e-6) << t / T;
  }
}

TEST(FlipProgram, RejectsBadRotationDuration) {
  EXPECT_THROW(FlipProgram(200, 0.5, 2.5, 0.0), std::invalid_argument);
  EXPECT_THROW(FlipProgram(200, 0.5, 2.5, 0.6), std::invalid_argument);
  EXPECT_NO_THROW(FlipProgram(200, 0.5, 2.5, 0.5));
}

// ---------------------------------------------------------------- PsiAdd

// seed 003 eqs. 5-6 written out directly, t normalised time in [0, 1), the window
// W = H(t - 3/8 - dt) - H(t - 7/8 - dt) read modulo 1
Jet psi_add_direct(Real tn, Real a, Real dt, Real f) {
  const Real w = 4 * kPi * f;
  Jet out{a * std::cos(4 * kPi * tn) + a, -a * w * std::sin(4 * kPi * tn),
          -a * w * w * std::cos(4 * kPi * tn)};
  const Real s = 0.375 + dt, e = 0.875 + dt;
  const bool in = (tn >= s && tn < e) || (tn + 1 >= s && tn + 1 < e);
  if (in) {
    const Real th = 4 * kPi * (tn - dt);
    out.v += a * std::sin(th) + a;
    out.d1 += a * w * std::cos(th);
    out.d2 += -a * w * w * std::sin(th);
  }
  return out;
}

TEST(PsiAddProgram, MatchesSeed003Equations) {
  const Real f = 25, T = 1 / f, a = deg(12);
  const auto base = fourier3(f);
  for (Real dt : {1.0 / 16, 0.25}) {
    for (Real sign : {1.0, -1.0}) {
      const PsiAddProgram p(base, f, a, dt, sign);
      for (int i = 0; i < 400; ++i) {
        const Real tn = (static_cast<Real>(i) + kGolden) / 400;
        for (int k : {0, 3}) {
          const Real t = (tn + k) * T;
          const Jet b = base->eval(t), j = p.eval(t), d = psi_add_direct(tn, sign * a, dt, f);
          EXPECT_NEAR(j.v, b.v + d.v, 1e-12) << dt << " " << tn;
          EXPECT_NEAR(j.d1, b.d1 + d.d1, 1e-9) << dt << " " << tn;
          EXPECT_NEAR(j.d2, b.d2 + d.d2, 1e-6) << dt << " " << tn;
        }
      }
    }
  }
}

TEST(PsiAddProgram, Eq6AddsNothingOutsideUpstrokeWindow) {
  const Real f = 25, T = 1 / f, a = deg(12), dt = 1.0 / 16, w = 4 * kPi * f;
  const auto zero = std::make_shared<ConstantProgram>(0.0);
  const PsiAddProgram p(zero, f, a, dt);
  for (int i = 0; i < 400; ++i) {
    const Real tn = (static_cast<Real>(i) + kGolden) / 400;
    const Jet j = p.eval(tn * T);
    const Real add1 = a * std::cos(4 * kPi * tn) + a;
    const Real add2 = j.v - add1;
    if (tn < 0.375 + dt || tn > 0.875 + dt) {
      EXPECT_NEAR(add2, 0.0, 1e-14) << tn;
      EXPECT_NEAR(j.d1, -a * w * std::sin(4 * kPi * tn), 1e-9) << tn;
    } else {
      EXPECT_GE(add2, -1e-14) << tn; // the bump sin + 1 >= 0
      EXPECT_LE(add2, 2 * a + 1e-14) << tn;
    }
  }
  // inside the window the bump peaks at 2 psi_add (sin = 1 at t = 5/8 + dt)
  EXPECT_NEAR(p.eval((0.625 + dt) * T).v - (a * std::cos(4 * kPi * (0.625 + dt)) + a), 2 * a,
              1e-12);
}

TEST(PsiAddProgram, WindowEdgesAreC1WithCurvatureJump) {
  const Real f = 25, T = 1 / f, a = deg(12), dt = 1.0 / 16, w = 4 * kPi * f, eps = 1e-9 * T;
  const auto zero = std::make_shared<ConstantProgram>(0.0);
  const PsiAddProgram p(zero, f, a, dt);
  for (Real edge : {0.375 + dt, 0.875 + dt}) {
    const Jet l = p.eval(edge * T - eps), r = p.eval(edge * T + eps);
    // eq. 5 alone changes by ~2 eps a w over the gap; a jump would be O(a)
    EXPECT_NEAR(l.v, r.v, 1e-6 * a) << edge;
    EXPECT_NEAR(l.d1, r.d1, 1e-6 * a * w) << edge;
    // sin(4 pi (edge - dt)) = -1 at both edges: eq. 6 contributes +a w^2 inside
    const Real jump = (edge < 0.5 + dt) ? (r.d2 - l.d2) : (l.d2 - r.d2);
    EXPECT_NEAR(jump, a * w * w, 1e-6 * a * w * w) << edge;
  }
}

} // namespace
} // namespace wb

namespace wb {
namespace {
TEST(FlipPhase, ShiftsThePatternLikeTheStrokePhase) {
  const Real f = 150;
  const FlipProgram a(f, deg(40), deg(160), 0.22, 0.0, 0.0),
      b(f, deg(40), deg(160), 0.22, 0.0, 0.1);
  const SmoothedTriangleProgram sa(f, deg(135), 0, 0.1, 0.0), sb(f, deg(135), 0, 0.1, 0.1);
  for (int i = 0; i < 50; ++i) {
    const Real t = 0.0123 * i / f;
    EXPECT_NEAR(b.eval(t).v, a.eval(t + 0.1 / f).v, 1e-12);
    EXPECT_NEAR(sb.eval(t).v, sa.eval(t + 0.1 / f).v, 1e-12);
  }
}
} // namespace
} // namespace wb
