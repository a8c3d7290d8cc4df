#include "render/ticks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace wb::render {

namespace {

double nice_step(double span, int target) {
  const double raw = span / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double n = f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10;
  return n * mag;
}

void widen_degenerate(double &lo, double &hi) {
  if (hi < lo)
    std::swap(lo, hi);
  if (hi - lo <= 1e-300 * std::max(1.0, std::abs(lo))) {
    const double d = lo == 0 ? 1 : std::abs(lo) * 0.1;
    lo -= d;
    hi += d;
  }
}

} // namespace

std::string tick_label(double v, double step) {
  if (std::abs(v) < step * 1e-9)
    v = 0;
  char buf[64];
  const double mag = std::max(std::abs(v), std::abs(step));
  if (mag >= 1e6 || mag < 1e-4) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  } else {
    const int decimals = std::max(0, int(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 9), v);
  }
  // U+2212 MINUS SIGN for the sign of the value and of an exponent ("3e−05")
  std::string s;
  for (const char *c = buf; *c; ++c)
    s += *c == '-' ? std::string("\xE2\x88\x92") : std::string(1, *c);
  return s;
}

Ticks nice_ticks(double lo, double hi, int target) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi))
    return t;
  widen_degenerate(lo, hi);
  t.step = nice_step(hi - lo, target);
  const double first = std::ceil(lo / t.step - 1e-9) * t.step;
  for (int k = 0; k < 1000; ++k) {
    const double v = first + k * t.step;
    if (v > hi + t.step * 1e-9)
      break;
    t.values.push_back(v);
    t.labels.push_back(tick_label(v, t.step));
  }
  return t;
}

void nice_range(double &lo, double &hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi))
    return;
  widen_degenerate(lo, hi);
  const double step = nice_step(hi - lo, target);
  lo = std::floor(lo / step + 1e-9) * step;
  hi = std::ceil(hi / step - 1e-9) * step;
}

ScaledUnit si_prefixed(const std::string &unit, double max_abs) {
  static constexpr std::array<const char *, 8> kTakesPrefix = {"N",   "W",  "J", "m",
                                                               "N m", "Pa", "s", "N/m"};
  const bool takes =
      std::find(kTakesPrefix.begin(), kTakesPrefix.end(), unit) != kTakesPrefix.end();
  if (!takes || !(max_abs > 0) || !std::isfinite(max_abs))
    return {1, unit};
  struct Prefix {
    int exponent;
    const char *symbol;
  };
  static constexpr std::array<Prefix, 7> kPrefixes = {
      {{9, "G"}, {6, "M"}, {3, "k"}, {0, ""}, {-3, "m"}, {-6, "\xC2\xB5"}, {-9, "n"}}};
  // lengths and times in m/s stay unprefixed above milli (no "km" of a wing)
  for (const auto &p : kPrefixes) {
    if (max_abs >= std::pow(10.0, p.exponent) * 0.9999 || p.exponent == -9) {
      if ((unit == "m" || unit == "s") && p.exponent > 0)
        return {1, unit};
      return {std::pow(10.0, -p.exponent), std::string(p.symbol) + unit};
    }
  }
  return {1, unit};
}

} // namespace wb::render
