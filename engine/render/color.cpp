#include "render/color.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace wb::render {

namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

// anchor colours, evenly spaced in t; linear interpolation between them in sRGB
constexpr std::array<const char *, 9> kViridis = {"#440154", "#472c7a", "#3b518b",
                                                  "#2c718e", "#21908d", "#27ad81",
                                                  "#5cc863", "#aadc32", "#fde725"};
// ColorBrewer RdBu (11 classes), reversed so that negative values are blue
constexpr std::array<const char *, 11> kDiverging = {"#053061", "#2166ac", "#4393c3", "#92c5de",
                                                     "#d1e5f0", "#f7f7f7", "#fddbc7", "#f4a582",
                                                     "#d6604d", "#b2182b", "#67001f"};

template <std::size_t N> Rgba interpolate(const std::array<const char *, N> &anchors, double t) {
  if (!(t >= 0))
    t = 0; // NaN maps to the low end; callers draw NaN cells separately
  t = std::min(t, 1.0);
  const double s = t * double(N - 1);
  const auto i = std::min<std::size_t>(std::size_t(s), N - 2);
  const double f = s - double(i);
  const Rgba a = hex(anchors[i]), b = hex(anchors[i + 1]);
  auto mix = [f](std::uint8_t x, std::uint8_t y) {
    return std::uint8_t(std::lround(double(x) + f * (double(y) - double(x))));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b), 255};
}

} // namespace

Rgba hex(const char *s, std::uint8_t alpha) {
  if (!s || s[0] != '#')
    return {0, 0, 0, alpha};
  std::uint8_t v[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const int hi = hex_digit(s[1 + 2 * k]);
    const int lo = hi < 0 ? -1 : hex_digit(s[2 + 2 * k]);
    if (hi < 0 || lo < 0)
      return {0, 0, 0, alpha};
    v[k] = std::uint8_t(hi * 16 + lo);
  }
  return {v[0], v[1], v[2], alpha};
}

Rgba series_color(std::size_t i) {
  static constexpr std::array<const char *, kSeriesColors> kOkabeIto = {
      "#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#000000", "#F0E442"};
  return hex(kOkabeIto[i % kSeriesColors]);
}

Rgba colormap(Colormap map, double t) {
  return map == Colormap::kViridis ? interpolate(kViridis, t) : interpolate(kDiverging, t);
}

Rgba with_alpha(Rgba c, std::uint8_t alpha) {
  c.a = alpha;
  return c;
}

} // namespace wb::render
