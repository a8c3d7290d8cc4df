#pragma once
// Axis arithmetic: "nice" tick positions (1, 2, 5 x 10^k steps, Heckbert 1990), their labels,
// and SI prefixes for plotted units. Pure functions.
#include <string>
#include <vector>

namespace wb::render {

struct Ticks {
  std::vector<double> values; // inside [lo, hi]
  double step = 1;
  std::vector<std::string> labels;
};

// about `target` ticks covering [lo, hi]; lo == hi is widened; NaN/inf give an empty set
Ticks nice_ticks(double lo, double hi, int target = 6);

// widens [lo, hi] outward to multiples of the nice step (for axes that should end on a tick)
void nice_range(double &lo, double &hi, int target = 6);

// label of v with the precision the step needs; "−" (U+2212) for negatives, exponent form for
// very large or small magnitudes
std::string tick_label(double v, double step);

struct ScaledUnit {
  double factor = 1; // multiply values by this
  std::string unit;  // "mN", "µW", or the unit as given
};
// the SI prefix (G..n) that brings max_abs into [1, 1000) for units that take prefixes
// (N, W, J, m, N m, Pa, s, ...); units like deg, Hz ratios and "" are returned as they are
ScaledUnit si_prefixed(const std::string &unit, double max_abs);

} // namespace wb::render
