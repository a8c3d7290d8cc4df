#pragma once
// Text through FreeType: glyphs of a TrueType font from a Debian package (DejaVu Sans,
// fonts-dejavu-core) rasterized with anti-aliasing, cached per pixel size, and blended into an
// RGBA buffer. One Font per thread (thread_font()); FreeType handles are not shared.
#include "render/color.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

struct FT_LibraryRec_;
struct FT_FaceRec_;

namespace wb::render {

struct PixelView {
  std::uint8_t *data = nullptr; // RGBA, row 0 at the top
  int width = 0, height = 0;
};

struct TextExtent {
  int width = 0;   // advance width, px
  int ascent = 0;  // above the baseline, px
  int descent = 0; // below the baseline, px (positive)
};

enum class Align { kLeft, kCenter, kRight };

class Font {
public:
  // path empty: $WINGBEAT_FONT, else DejaVu Sans from fonts-dejavu-core; throws SimError(kIo)
  explicit Font(const std::string &path = "");
  ~Font();
  Font(const Font &) = delete;
  Font &operator=(const Font &) = delete;

  TextExtent measure(const std::string &utf8, int size_px);
  // draws with the baseline at y; x is the left, centre or right end per align
  void draw(PixelView img, double x, double y, const std::string &utf8, int size_px, Rgba color,
            Align align = Align::kLeft);
  // rotated 90 degrees counter-clockwise (reads bottom to top), centred on (cx, cy)
  void draw_vertical(PixelView img, double cx, double cy, const std::string &utf8, int size_px,
                     Rgba color);
  const std::string &path() const { return path_; }

private:
  struct Glyph {
    int left = 0, top = 0, w = 0, h = 0, advance = 0; // px; advance in 1/64 px
    std::vector<std::uint8_t> coverage;
  };
  const Glyph &glyph(char32_t c, int size_px);
  void set_size(int size_px);

  FT_LibraryRec_ *lib_ = nullptr;
  FT_FaceRec_ *face_ = nullptr;
  std::string path_;
  int size_ = 0;
  std::map<std::pair<int, char32_t>, Glyph> cache_;
};

Font &thread_font();

// UTF-8 to code points; invalid bytes become U+FFFD
std::u32string decode_utf8(const std::string &s);

} // namespace wb::render
