#pragma once
// Draws a Figure with OpenGL into this thread's off-screen context, then its text with
// FreeType, and returns pixels or PNG bytes. Same Figure, same bytes: no time, no randomness,
// painter's order fixed by the Figure.
#include "render/figure.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace wb::render {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba; // row 0 at the top
};

// throws SimError(kInvalidInput) for a size outside 16..8192 px or a malformed Field,
// SimError(kIo) when OSMesa or the font are unavailable
Image render_image(const Figure &fig);
std::string render_png(const Figure &fig);

inline constexpr int kMinSize_px = 16, kMaxSize_px = 8192;

} // namespace wb::render
