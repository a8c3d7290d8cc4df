#include "render/font.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include <ft2build.h>
#include FT_FREETYPE_H

namespace wb::render {

namespace {
constexpr const char *kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

void blend(PixelView img, int x, int y, Rgba c, unsigned coverage) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height || coverage == 0)
    return;
  std::uint8_t *p = img.data + (std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 4;
  const unsigned a = coverage * c.a / 255;
  p[0] = std::uint8_t((p[0] * (255 - a) + c.r * a + 127) / 255);
  p[1] = std::uint8_t((p[1] * (255 - a) + c.g * a + 127) / 255);
  p[2] = std::uint8_t((p[2] * (255 - a) + c.b * a + 127) / 255);
  p[3] = 255;
}
} // namespace

std::u32string decode_utf8(const std::string &s) {
  std::u32string out;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    const int n = b < 0x80 ? 0 : (b >> 5) == 6 ? 1 : (b >> 4) == 14 ? 2 : (b >> 3) == 30 ? 3 : -1;
    char32_t c = n <= 0 ? b : char32_t(b & (0x3F >> n));
    bool ok = n >= 0 && i + std::size_t(n) < s.size();
    for (int k = 1; ok && k <= n; ++k) {
      const auto cb = static_cast<unsigned char>(s[i + std::size_t(k)]);
      ok = (cb & 0xC0) == 0x80;
      c = (c << 6) | (cb & 0x3F);
    }
    // RFC 3629: no overlong forms, no UTF-16 surrogates, nothing above U+10FFFF
    static constexpr char32_t kMinOf[4] = {0, 0x80, 0x800, 0x10000};
    if (ok && n > 0 && (c < kMinOf[n] || c > 0x10FFFF || (c >= 0xD800 && c <= 0xDFFF)))
      ok = false;
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    out.push_back(c);
    i += std::size_t(n) + 1;
  }
  return out;
}

Font::Font(const std::string &path) {
  path_ = path;
  if (path_.empty()) {
    const char *env = std::getenv("WINGBEAT_FONT");
    path_ = env && *env ? env : kDefaultFont;
  }
  if (!std::filesystem::exists(path_))
    throw SimError(ErrorKind::kIo, "",
                   "font " + path_ + " not found (install fonts-dejavu-core or set WINGBEAT_FONT)");
  if (FT_Init_FreeType(&lib_) != 0)
    throw SimError(ErrorKind::kIo, "", "FreeType could not be initialised");
  if (FT_New_Face(lib_, path_.c_str(), 0, &face_) != 0) {
    FT_Done_FreeType(lib_);
    throw SimError(ErrorKind::kIo, "", "FreeType could not open the font " + path_);
  }
}

Font::~Font() {
  if (face_)
    FT_Done_Face(face_);
  if (lib_)
    FT_Done_FreeType(lib_);
}

void Font::set_size(int size_px) {
  if (size_ != size_px) {
    FT_Set_Pixel_Sizes(face_, 0, FT_UInt(size_px));
    size_ = size_px;
  }
}

const Font::Glyph &Font::glyph(char32_t c, int size_px) {
  const auto key = std::make_pair(size_px, c);
  if (auto it = cache_.find(key); it != cache_.end())
    return it->second;
  set_size(size_px);
  Glyph g;
  FT_UInt index = FT_Get_Char_Index(face_, c);
  if (index == 0)
    index = FT_Get_Char_Index(face_, 0xFFFD);
  if (FT_Load_Glyph(face_, index, FT_LOAD_TARGET_LIGHT) == 0 &&
      FT_Render_Glyph(face_->glyph, FT_RENDER_MODE_NORMAL) == 0) {
    const FT_GlyphSlot s = face_->glyph;
    g.left = s->bitmap_left;
    g.top = s->bitmap_top;
    g.w = int(s->bitmap.width);
    g.h = int(s->bitmap.rows);
    g.advance = int(s->advance.x);
    g.coverage.resize(std::size_t(g.w) * std::size_t(g.h));
    for (int r = 0; r < g.h; ++r)
      std::copy_n(s->bitmap.buffer + std::ptrdiff_t(r) * s->bitmap.pitch, g.w,
                  g.coverage.begin() + std::ptrdiff_t(r) * g.w);
  }
  return cache_.emplace(key, std::move(g)).first->second;
}

TextExtent Font::measure(const std::string &utf8, int size_px) {
  set_size(size_px);
  TextExtent e;
  long advance = 0;
  for (char32_t c : decode_utf8(utf8))
    advance += glyph(c, size_px).advance;
  e.width = int((advance + 63) / 64);
  set_size(size_px);
  e.ascent = int(face_->size->metrics.ascender / 64);
  e.descent = int(-face_->size->metrics.descender / 64);
  return e;
}

void Font::draw(PixelView img, double x, double y, const std::string &utf8, int size_px, Rgba color,
                Align align) {
  if (align != Align::kLeft) {
    const int w = measure(utf8, size_px).width;
    x -= align == Align::kCenter ? w / 2.0 : w;
  }
  long pen = std::lround(x * 64);
  const int base = int(std::lround(y));
  for (char32_t c : decode_utf8(utf8)) {
    const Glyph &g = glyph(c, size_px);
    const int gx = int((pen + 32) / 64) + g.left, gy = base - g.top;
    for (int r = 0; r < g.h; ++r)
      for (int q = 0; q < g.w; ++q)
        blend(img, gx + q, gy + r, color, g.coverage[std::size_t(r * g.w + q)]);
    pen += g.advance;
  }
}

void Font::draw_vertical(PixelView img, double cx, double cy, const std::string &utf8, int size_px,
                         Rgba color) {
  // draw horizontally into a coverage buffer, then copy it rotated by +90 degrees
  const TextExtent e = measure(utf8, size_px);
  const int w = e.width + 2, h = e.ascent + e.descent + 2;
  std::vector<std::uint8_t> tmp(std::size_t(w) * std::size_t(h) * 4, 0);
  PixelView t{tmp.data(), w, h};
  Font::draw(t, 1, 1 + e.ascent, utf8, size_px, Rgba{255, 255, 255, 255});
  const int ox = int(std::lround(cx - h / 2.0)), oy = int(std::lround(cy + w / 2.0));
  for (int r = 0; r < h; ++r)
    for (int q = 0; q < w; ++q) {
      const unsigned cov = tmp[(std::size_t(r) * std::size_t(w) + std::size_t(q)) * 4];
      // (q, r) -> (r, -q): the text's left end goes to the bottom
      blend(img, ox + r, oy - q, color, cov);
    }
}

Font &thread_font() {
  thread_local std::unique_ptr<Font> font;
  if (!font)
    font = std::make_unique<Font>();
  return *font;
}

} // namespace wb::render
