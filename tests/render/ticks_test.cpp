// Axis arithmetic: nice tick steps, ranges, labels and SI prefixes (render/ticks.hpp).
#include "render/ticks.hpp"
#include "support/common.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <utility>

namespace wb::render {
namespace {

const std::string kMinus = "\xE2\x88\x92"; // U+2212
using wbtest::kMicro;

// step == m * 10^k with m in {1, 2, 5}
bool is_nice_step(double step) {
  if (!(step > 0) || !std::isfinite(step))
    return false;
  const double mag = std::pow(10.0, std::floor(std::log10(step) + 1e-12));
  const double m = step / mag;
  for (double n : {1.0, 2.0, 5.0, 10.0})
    if (std::abs(m - n) < 1e-9 * n)
      return true;
  return false;
}

const std::pair<double, double> kRanges[] = {
    {0, 1},       {0, 10},     {-1, 1},          {0.13, 9.7},    {-3.3e-4, 7.1e-4},
    {150, 152},   {-80, 80},   {1e6, 3.5e6},     {0.999, 1.001}, {-2.5e-9, -1e-9},
    {42, 42.001}, {-7, 123.4}, {1e-12, 2.7e-12}, {0, 0.06},      {-1e5, 2e5}};

TEST(NiceTicks, StepsAreOneTwoFiveTimesAPowerOfTen) {
  for (const auto &[lo, hi] : kRanges) {
    const Ticks t = nice_ticks(lo, hi, 6);
    EXPECT_TRUE(is_nice_step(t.step)) << lo << ".." << hi << ": step " << t.step;
  }
}

TEST(NiceTicks, ValuesAreMultiplesOfTheStepInsideAndCoveringTheRange) {
  for (const auto &[lo, hi] : kRanges) {
    const Ticks t = nice_ticks(lo, hi, 6);
    ASSERT_FALSE(t.values.empty()) << lo << ".." << hi;
    const double eps = t.step * 1e-6;
    for (double v : t.values) {
      EXPECT_GE(v, lo - eps) << lo << ".." << hi;
      EXPECT_LE(v, hi + eps) << lo << ".." << hi;
      EXPECT_NEAR(v / t.step, std::round(v / t.step), 1e-6) << v << " step " << t.step;
    }
    for (std::size_t i = 1; i < t.values.size(); ++i)
      EXPECT_NEAR(t.values[i] - t.values[i - 1], t.step, eps);
    // no tick missing at either end: the next one outside would be outside the range
    EXPECT_LT(t.values.front() - t.step, lo + eps) << lo << ".." << hi;
    EXPECT_GT(t.values.back() + t.step, hi - eps) << lo << ".." << hi;
    // about 6 ticks: a 1-2-5 step is within a factor 1.5 below and 10/7 above span/6
    EXPECT_GE(t.values.size(), 4u) << lo << ".." << hi;
    EXPECT_LE(t.values.size(), 10u) << lo << ".." << hi;
  }
}

TEST(NiceTicks, TargetChangesTheDensity) {
  EXPECT_LT(nice_ticks(0, 100, 3).values.size(), nice_ticks(0, 100, 12).values.size());
  EXPECT_DOUBLE_EQ(nice_ticks(0, 1, 5).step, 0.2);
  EXPECT_DOUBLE_EQ(nice_ticks(0, 1, 10).step, 0.1);
  EXPECT_DOUBLE_EQ(nice_ticks(0, 100, 2).step, 50);
}

TEST(NiceTicks, LabelsMatchTheValues) {
  const Ticks t = nice_ticks(-1, 1, 4);
  ASSERT_EQ(t.labels.size(), t.values.size());
  for (std::size_t i = 0; i < t.values.size(); ++i)
    EXPECT_EQ(t.labels[i], tick_label(t.values[i], t.step));
  EXPECT_EQ(t.labels.front(), kMinus + "1.0");
  EXPECT_EQ(t.labels.back(), "1.0");
}

TEST(NiceTicks, DegenerateRangeIsWidened) {
  for (double v : {0.0, 5.0, -3.0, 1e-6, 2e9}) {
    const Ticks t = nice_ticks(v, v, 6);
    ASSERT_GE(t.values.size(), 2u) << v;
    EXPECT_LE(t.values.front(), v) << v;
    EXPECT_GE(t.values.back(), v) << v;
    EXPECT_TRUE(is_nice_step(t.step)) << v;
  }
}

TEST(NiceTicks, ReversedRangeIsSwapped) {
  const Ticks a = nice_ticks(10, 0, 6), b = nice_ticks(0, 10, 6);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.labels, b.labels);
}

TEST(NiceTicks, NaNAndInfinityGiveNoTicks) {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(nice_ticks(nan, 1).values.empty());
  EXPECT_TRUE(nice_ticks(0, nan).values.empty());
  EXPECT_TRUE(nice_ticks(nan, nan).labels.empty());
  EXPECT_TRUE(nice_ticks(0, inf).values.empty());
  EXPECT_TRUE(nice_ticks(-inf, inf).values.empty());
}

TEST(NiceRange, WidensOutwardToMultiplesOfTheStep) {
  for (const auto &[lo0, hi0] : kRanges) {
    double lo = lo0, hi = hi0;
    nice_range(lo, hi, 6);
    EXPECT_LE(lo, lo0) << lo0 << ".." << hi0;
    EXPECT_GE(hi, hi0) << lo0 << ".." << hi0;
    const double step = nice_ticks(lo0, hi0, 6).step;
    EXPECT_NEAR(lo / step, std::round(lo / step), 1e-6) << lo0 << ".." << hi0;
    EXPECT_NEAR(hi / step, std::round(hi / step), 1e-6) << lo0 << ".." << hi0;
    EXPECT_LE(hi - lo, hi0 - lo0 + 2 * step * (1 + 1e-9)) << lo0 << ".." << hi0;
  }
  double lo = 0.13, hi = 9.7;
  nice_range(lo, hi, 6);
  EXPECT_DOUBLE_EQ(lo, 0);
  EXPECT_DOUBLE_EQ(hi, 10);
}

TEST(NiceRange, AlreadyNiceRangeIsKept) {
  double lo = -2, hi = 4;
  nice_range(lo, hi, 6);
  EXPECT_DOUBLE_EQ(lo, -2);
  EXPECT_DOUBLE_EQ(hi, 4);
}

TEST(NiceRange, DegenerateAndNaN) {
  double lo = 3, hi = 3;
  nice_range(lo, hi);
  EXPECT_LT(lo, 3);
  EXPECT_GT(hi, 3);
  double a = std::nan(""), b = 1;
  nice_range(a, b);
  EXPECT_TRUE(std::isnan(a));
  EXPECT_EQ(b, 1);
}

TEST(TickLabel, PrecisionFollowsTheStep) {
  EXPECT_EQ(tick_label(2, 1), "2");
  EXPECT_EQ(tick_label(20, 10), "20");
  EXPECT_EQ(tick_label(0.5, 0.5), "0.5");
  EXPECT_EQ(tick_label(1, 0.5), "1.0");
  EXPECT_EQ(tick_label(0.25, 0.05), "0.25");
  EXPECT_EQ(tick_label(0.002, 0.001), "0.002");
  EXPECT_EQ(tick_label(150, 50), "150");
  EXPECT_EQ(tick_label(1.2, 0.2), "1.2");
}

TEST(TickLabel, NegativesUseTheMinusSign) {
  EXPECT_EQ(tick_label(-3, 1), kMinus + "3");
  EXPECT_EQ(tick_label(-0.4, 0.2), kMinus + "0.4");
  EXPECT_EQ(tick_label(-2e6, 1e6), kMinus + "2e+06");
  EXPECT_EQ(tick_label(-3e-5, 1e-5).rfind(kMinus, 0), 0u);
  for (double v : {-1.0, -0.5, -250.0})
    EXPECT_EQ(tick_label(v, 0.5).find('-'), std::string::npos) << v;
}

TEST(TickLabel, RoundingNoiseAroundZeroIsZero) {
  EXPECT_EQ(tick_label(1e-17, 0.1), "0.0");
  EXPECT_EQ(tick_label(-1e-17, 0.1), "0.0");
  EXPECT_EQ(tick_label(-0.0, 1), "0");
  EXPECT_EQ(tick_label(-1e-12, 1), "0");
}

TEST(TickLabel, ExponentFormForVeryLargeAndSmall) {
  EXPECT_EQ(tick_label(2e6, 1e6), "2e+06");
  EXPECT_EQ(tick_label(2.5e7, 5e6), "2.5e+07");
  EXPECT_EQ(tick_label(3e-5, 1e-5), "3e" + kMinus + "05"); // U+2212 in the exponent too
  EXPECT_EQ(tick_label(-3e-5, 1e-5), kMinus + "3e" + kMinus + "05");
  EXPECT_EQ(tick_label(0, 1e-5), "0");
  // 1e4 and 1e-3 are still written out
  EXPECT_EQ(tick_label(10000, 5000), "10000");
  EXPECT_EQ(tick_label(0.001, 0.001), "0.001");
}

TEST(SiPrefixed, ForceOfAFewHundredMicronewtons) {
  const ScaledUnit s = si_prefixed("N", 3e-4);
  EXPECT_EQ(s.unit, kMicro + "N");
  EXPECT_DOUBLE_EQ(s.factor, 1e6);
  EXPECT_EQ(si_prefixed("N", 1.5e-3).unit, "mN");
  EXPECT_DOUBLE_EQ(si_prefixed("N", 1.5e-3).factor, 1e3);
  EXPECT_EQ(si_prefixed("N", 2.0).unit, "N");
  EXPECT_DOUBLE_EQ(si_prefixed("N", 2.0).factor, 1);
}

TEST(SiPrefixed, ScaledMaximumLandsInOneToThousand) {
  for (const char *unit : {"N", "W", "J", "Pa", "N m"})
    for (double m : {2e-9, 3e-8, 4.5e-7, 3e-4, 0.02, 0.7, 1.0, 12.0, 999.0, 5e3, 2e7, 3e10}) {
      const ScaledUnit s = si_prefixed(unit, m);
      EXPECT_GE(m * s.factor, 0.999) << unit << " " << m;
      EXPECT_LT(m * s.factor, 1000) << unit << " " << m;
      EXPECT_NE(s.unit.find(unit), std::string::npos) << unit << " " << m;
    }
  EXPECT_EQ(si_prefixed("W", 2e-6).unit, kMicro + "W");
  EXPECT_EQ(si_prefixed("Pa", 2.5e5).unit, "kPa");
  EXPECT_EQ(si_prefixed("N m", 3e-7).unit, "nN m");
  EXPECT_EQ(si_prefixed("J", 3e10).unit, "GJ");
}

TEST(SiPrefixed, LengthsAndTimesGetNoKilo) {
  EXPECT_EQ(si_prefixed("m", 1500).unit, "m");
  EXPECT_DOUBLE_EQ(si_prefixed("m", 1500).factor, 1);
  EXPECT_EQ(si_prefixed("s", 3600).unit, "s");
  EXPECT_EQ(si_prefixed("m", 0.004).unit, "mm");
  EXPECT_DOUBLE_EQ(si_prefixed("m", 0.004).factor, 1e3);
  EXPECT_EQ(si_prefixed("s", 0.0066).unit, "ms");
}

TEST(SiPrefixed, OtherUnitsAreReturnedAsGiven) {
  for (const char *unit : {"deg", "Hz", "", "m/s", "1/s", "W/kg body", "rad"}) {
    const ScaledUnit s = si_prefixed(unit, 3e-4);
    EXPECT_EQ(s.unit, unit);
    EXPECT_DOUBLE_EQ(s.factor, 1) << unit;
  }
}

TEST(SiPrefixed, ZeroAndNonFiniteMaximaKeepTheUnit) {
  for (double m : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    const ScaledUnit s = si_prefixed("N", m);
    EXPECT_EQ(s.unit, "N") << m;
    EXPECT_DOUBLE_EQ(s.factor, 1) << m;
  }
}

} // namespace
} // namespace wb::render
