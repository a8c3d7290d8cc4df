// Colours: hex parsing, the Okabe-Ito series, viridis and the diverging map (render/color.hpp).
#include "render/color.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <gtest/gtest.h>

namespace wb::render {
namespace {

// CIE L* (D65) of an sRGB colour
double lightness(Rgba c) {
  auto linear = [](std::uint8_t v) {
    const double s = v / 255.0;
    return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
  };
  const double y = 0.2126 * linear(c.r) + 0.7152 * linear(c.g) + 0.0722 * linear(c.b);
  return y > 216.0 / 24389 ? 116 * std::cbrt(y) - 16 : y * 24389.0 / 27;
}

int distance(Rgba a, Rgba b) {
  return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
}

TEST(Hex, ParsesUpperAndLowerCase) {
  EXPECT_EQ(hex("#0072B2"), (Rgba{0, 114, 178, 255}));
  EXPECT_EQ(hex("#0072b2"), (Rgba{0, 114, 178, 255}));
  EXPECT_EQ(hex("#FFFFFF"), (Rgba{255, 255, 255, 255}));
  EXPECT_EQ(hex("#000000", 7), (Rgba{0, 0, 0, 7}));
  EXPECT_EQ(hex("#d55e00", 128), (Rgba{213, 94, 0, 128}));
}

TEST(Hex, MalformedIsBlackWithTheAlpha) {
  for (const char *s : {"0072B2", "#12", "#1", "#", "", "#gg0000", "#00zz00", "#0000 0"})
    EXPECT_EQ(hex(s, 200), (Rgba{0, 0, 0, 200})) << '"' << s << '"';
  EXPECT_EQ(hex(nullptr), (Rgba{0, 0, 0, 255}));
}

TEST(SeriesColor, OkabeItoOrderDistinctAndRepeating) {
  EXPECT_EQ(series_color(0), hex("#0072B2"));
  EXPECT_EQ(series_color(1), hex("#D55E00"));
  EXPECT_EQ(series_color(6), (Rgba{0, 0, 0, 255}));
  for (std::size_t i = 0; i < kSeriesColors; ++i) {
    EXPECT_EQ(series_color(i).a, 255);
    EXPECT_EQ(series_color(i), series_color(i + kSeriesColors));
    for (std::size_t j = 0; j < i; ++j)
      EXPECT_GT(distance(series_color(i), series_color(j)), 60) << i << " vs " << j;
  }
}

TEST(Colormap, ViridisEndpoints) {
  EXPECT_EQ(colormap(Colormap::kViridis, 0), hex("#440154"));
  EXPECT_EQ(colormap(Colormap::kViridis, 1), hex("#fde725"));
  EXPECT_EQ(colormap(Colormap::kViridis, 0.5), hex("#21908d"));
}

TEST(Colormap, ViridisLightnessIncreasesMonotonically) {
  double previous = lightness(colormap(Colormap::kViridis, 0));
  for (int k = 1; k <= 200; ++k) {
    const double l = lightness(colormap(Colormap::kViridis, k / 200.0));
    EXPECT_GE(l, previous - 0.25) << "t = " << k / 200.0;
    previous = l;
  }
  EXPECT_GT(lightness(colormap(Colormap::kViridis, 1)) - lightness(colormap(Colormap::kViridis, 0)),
            60);
}

TEST(Colormap, DivergingBlueWhiteRed) {
  const Rgba lo = colormap(Colormap::kDiverging, 0), mid = colormap(Colormap::kDiverging, 0.5),
             hi = colormap(Colormap::kDiverging, 1);
  EXPECT_GT(lo.b, lo.r + 60);
  EXPECT_GT(hi.r, hi.b + 60);
  EXPECT_GE(std::min({mid.r, mid.g, mid.b}), 240);
  EXPECT_LE(distance(mid, Rgba{255, 255, 255, 255}), 30);
  // lightness rises towards the middle from both ends
  for (int k = 1; k <= 50; ++k) {
    EXPECT_GE(lightness(colormap(Colormap::kDiverging, k / 100.0)),
              lightness(colormap(Colormap::kDiverging, (k - 1) / 100.0)) - 0.25);
    EXPECT_GE(lightness(colormap(Colormap::kDiverging, 1 - k / 100.0)),
              lightness(colormap(Colormap::kDiverging, 1 - (k - 1) / 100.0)) - 0.25);
  }
  // roughly symmetric in lightness
  for (double t : {0.0, 0.1, 0.25, 0.4})
    EXPECT_NEAR(lightness(colormap(Colormap::kDiverging, t)),
                lightness(colormap(Colormap::kDiverging, 1 - t)), 12)
        << t;
}

TEST(Colormap, ClampsOutOfRangeAndNaN) {
  for (Colormap m : {Colormap::kViridis, Colormap::kDiverging}) {
    EXPECT_EQ(colormap(m, -3), colormap(m, 0));
    EXPECT_EQ(colormap(m, 7), colormap(m, 1));
    EXPECT_EQ(colormap(m, std::nan("")), colormap(m, 0));
    EXPECT_EQ(colormap(m, 0.3).a, 255);
  }
}

TEST(Colormap, ContinuousBetweenAnchors) {
  for (Colormap m : {Colormap::kViridis, Colormap::kDiverging})
    for (int k = 1; k <= 1000; ++k)
      EXPECT_LE(distance(colormap(m, k / 1000.0), colormap(m, (k - 1) / 1000.0)), 12) << k;
}

TEST(WithAlpha, ChangesOnlyAlpha) {
  EXPECT_EQ(with_alpha(hex("#0072B2"), 80), (Rgba{0, 114, 178, 80}));
}

} // namespace
} // namespace wb::render
