#pragma once
// Colours of wingbeat's plots. Lines use the Okabe–Ito palette (Okabe & Ito 2008, "Color
// universal design"), distinguishable under the common colour-vision deficiencies; maps use
// viridis (sequential, perceptually uniform, van der Walt & Smith 2015) and ColorBrewer RdBu
// (diverging, Brewer 2002), both colour-blind safe. Pure functions, no state.
#include <cstdint>
#include <string>

namespace wb::render {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  friend bool operator==(const Rgba &, const Rgba &) = default;
};

// "#rrggbb" -> colour; returns black for a malformed string (only literals are passed)
Rgba hex(const char *rrggbb, std::uint8_t alpha = 255);

// the i-th series colour (Okabe–Ito order chosen for white backgrounds: blue, vermillion,
// bluish green, orange, reddish purple, sky blue, black, yellow; then repeats)
Rgba series_color(std::size_t i);
inline constexpr std::size_t kSeriesColors = 8;

enum class Colormap { kViridis, kDiverging };

// colour of t in [0, 1] (clamped); kDiverging: 0 blue, 0.5 near white, 1 red
Rgba colormap(Colormap map, double t);

Rgba with_alpha(Rgba c, std::uint8_t alpha);

} // namespace wb::render
