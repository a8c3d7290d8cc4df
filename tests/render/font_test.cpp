// Text: UTF-8 decoding, FreeType measuring and drawing into RGBA buffers (render/font.hpp).
#include "render/font.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <thread>
#include <vector>

namespace wb::render {
namespace {

constexpr char32_t kReplacement = 0xFFFD;

struct Canvas {
  int width, height;
  std::vector<std::uint8_t> rgba;
  Canvas(int w, int h) : width(w), height(h), rgba(std::size_t(w) * std::size_t(h) * 4, 255) {}
  PixelView view() { return {rgba.data(), width, height}; }
  bool inked(int x, int y) const {
    return rgba[(std::size_t(y) * std::size_t(width) + x) * 4] < 128;
  }
};

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1; // inclusive; empty when x1 < x0
  bool empty() const { return x1 < x0; }
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
};

Box ink_box(const Canvas &c) {
  Box b;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x)
      if (c.inked(x, y)) {
        b.x0 = std::min(b.x0, x);
        b.y0 = std::min(b.y0, y);
        b.x1 = std::max(b.x1, x);
        b.y1 = std::max(b.y1, y);
      }
  return b;
}

const Rgba kBlack{0, 0, 0, 255};

TEST(DecodeUtf8, Ascii) {
  EXPECT_EQ(decode_utf8("force (N)"), U"force (N)");
  EXPECT_EQ(decode_utf8(""), U"");
  EXPECT_EQ(decode_utf8(std::string("a\0b", 3)), std::u32string(U"a\0b", 3));
}

TEST(DecodeUtf8, MultiByteSequences) {
  EXPECT_EQ(decode_utf8("\xC2\xB5N"), U"\u00B5N"); // 2 bytes: micro sign
  EXPECT_EQ(decode_utf8("\xCE\xBB"), U"\u03BB");   // 2 bytes: lambda
  EXPECT_EQ(decode_utf8("\xE2\x88\x92"
                        "1"),
            U"\u22121");                                           // 3 bytes: minus sign
  EXPECT_EQ(decode_utf8("r\xE2\x82\x82"), U"r\u2082");             // 3 bytes: subscript 2
  EXPECT_EQ(decode_utf8("\xEF\xBF\xBD"), U"\uFFFD");               // 3 bytes: U+FFFD itself
  EXPECT_EQ(decode_utf8("\xF0\x9F\xA6\x8B"), U"\U0001F98B");       // 4 bytes: butterfly
  EXPECT_EQ(decode_utf8("\xF4\x8F\xBF\xBF"), U"\U0010FFFF");       // the last code point
  EXPECT_EQ(decode_utf8("\xDF\xBF\xE0\xA0\x80"), U"\u07FF\u0800"); // 2/3-byte boundary
  EXPECT_EQ(decode_utf8("\xEF\xBF\xBF\xF0\x90\x80\x80"), U"\uFFFF\U00010000"); // 3/4 boundary
}

TEST(DecodeUtf8, TruncatedSequencesBecomeReplacementCharacters) {
  for (const std::string s : {"\xC2", "\xE2\x88", "\xF0\x9F\xA6", "\xE2"}) {
    const std::u32string d = decode_utf8("a" + s);
    ASSERT_GE(d.size(), 2u);
    EXPECT_EQ(d[0], U'a');
    for (std::size_t i = 1; i < d.size(); ++i)
      EXPECT_EQ(d[i], kReplacement);
  }
  // the character after a cut sequence survives
  const std::u32string d = decode_utf8("\xE2\x88z");
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(d.back(), U'z');
  EXPECT_EQ(d.front(), kReplacement);
}

TEST(DecodeUtf8, InvalidBytesBecomeReplacementCharacters) {
  EXPECT_EQ(decode_utf8("\x80"), U"\uFFFD"); // lone continuation byte
  EXPECT_EQ(decode_utf8("\xBF"
                        "a"),
            U"\uFFFDa"); // continuation byte, then ASCII
  EXPECT_EQ(decode_utf8("\xFF"), U"\uFFFD");
  EXPECT_EQ(decode_utf8("\xFE\xF8"), U"\uFFFD\uFFFD");
  EXPECT_EQ(decode_utf8("\xC3"
                        "A"),
            U"\uFFFDA"); // lead byte without its continuation
  EXPECT_EQ(decode_utf8("x\xE2\x28\xA1y").front(), U'x');
  const std::u32string d = decode_utf8("x\xE2\x28\xA1y");
  EXPECT_EQ(d.back(), U'y');
  EXPECT_NE(d.find(U'('), std::u32string::npos); // 0x28 is ASCII, not swallowed
  for (char32_t c : d)
    EXPECT_TRUE(c == U'x' || c == U'y' || c == U'(' || c == kReplacement) << unsigned(c);
}

// Regression (found by this suite): overlong encodings, UTF-16
// surrogates and code points above U+10FFFF are not UTF-8 (RFC 3629 section 3) and must
// become U+FFFD; decode_utf8 decodes them ("\xC0\xAF" to '/').
TEST(DecodeUtf8, OverlongSurrogateAndOutOfRangeAreInvalid) {
  for (const std::string s :
       {"\xC0\xAF", "\xC1\xBF", "\xE0\x80\xAF", "\xF0\x80\x80\xAF", "\xED\xA0\x80", "\xED\xBF\xBF",
        "\xF4\x90\x80\x80", "\xF7\xBF\xBF\xBF"}) {
    const std::u32string d = decode_utf8(s);
    ASSERT_FALSE(d.empty());
    for (char32_t c : d)
      EXPECT_EQ(c, kReplacement) << "a code point U+" << std::hex << unsigned(c)
                                 << " decoded from an invalid sequence of " << std::dec << s.size()
                                 << " bytes";
  }
}

TEST(Font, MissingFontFileIsAnIoError) {
  try {
    Font f("/nonexistent/font.ttf");
    FAIL() << "no exception";
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/font.ttf"), std::string::npos);
  }
}

TEST(Font, NotAFontIsAnIoError) {
  try {
    Font f("/etc/hostname");
    FAIL() << "no exception";
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
  }
}

TEST(Font, DefaultIsDejaVuSans) {
  EXPECT_NE(thread_font().path().find("DejaVu"), std::string::npos) << thread_font().path();
}

TEST(Font, MeasureGrowsWithTextAndSize) {
  Font &f = thread_font();
  const TextExtent one = f.measure("A", 16), four = f.measure("AAAA", 16),
                   big = f.measure("AAAA", 32);
  EXPECT_GT(one.width, 4);
  EXPECT_NEAR(four.width, 4 * one.width, 4);
  EXPECT_NEAR(big.width, 2 * four.width, 4);
  EXPECT_GT(one.ascent, 8);
  EXPECT_GT(one.descent, 1);
  EXPECT_GT(big.ascent, one.ascent);
  EXPECT_EQ(f.measure("", 16).width, 0);
  // the ascent is the font's, not the text's
  EXPECT_EQ(f.measure("a", 16).ascent, f.measure("A", 16).ascent);
}

TEST(Font, MissingGlyphsStillAdvance) {
  // a private-use code point has no glyph in DejaVu Sans; it is drawn as the replacement glyph
  EXPECT_GT(thread_font().measure("\xEE\x80\x80", 16).width, 2);
}

TEST(Font, DrawPutsInkRightOfXAndAboveTheBaseline) {
  Canvas c(120, 40);
  thread_font().draw(c.view(), 10, 30, "Hello", 16, kBlack);
  const Box b = ink_box(c);
  ASSERT_FALSE(b.empty());
  EXPECT_GE(b.x0, 9);
  EXPECT_LE(b.x1, 10 + thread_font().measure("Hello", 16).width + 1);
  EXPECT_LE(b.y1, 30); // no descender in "Hello"
  EXPECT_GE(b.y0, 30 - thread_font().measure("Hello", 16).ascent);
  EXPECT_GT(b.height(), 8);
}

TEST(Font, AlignmentRightAndCenter) {
  Canvas right(200, 40), centre(200, 40);
  thread_font().draw(right.view(), 150, 30, "Wing", 16, kBlack, Align::kRight);
  thread_font().draw(centre.view(), 100, 30, "Wing", 16, kBlack, Align::kCenter);
  const Box r = ink_box(right), m = ink_box(centre);
  ASSERT_FALSE(r.empty());
  ASSERT_FALSE(m.empty());
  EXPECT_LE(r.x1, 151);
  EXPECT_GE(r.x1, 145);
  EXPECT_NEAR(0.5 * (m.x0 + m.x1), 100, 3);
}

TEST(Font, DrawClipsAtTheBufferEdges) {
  Canvas c(30, 12);
  thread_font().draw(c.view(), -20, 8, "clipped text", 24, kBlack); // must not write outside
  thread_font().draw(c.view(), 20, 40, "below", 24, kBlack);
  EXPECT_FALSE(ink_box(c).empty());
}

TEST(Font, VerticalTextIsRotatedAndCentred) {
  Canvas c(60, 200);
  thread_font().draw_vertical(c.view(), 30, 100, "force (mN)", 16, kBlack);
  const Box b = ink_box(c);
  ASSERT_FALSE(b.empty());
  EXPECT_GT(b.height(), 3 * b.width());
  EXPECT_NEAR(0.5 * (b.y0 + b.y1), 100, 4);
  EXPECT_NEAR(0.5 * (b.x0 + b.x1), 30, 6);
  EXPECT_NEAR(b.height(), thread_font().measure("force (mN)", 16).width, 4);
}

TEST(Font, VerticalTextHasItsStartAtTheBottomAndItsTopToTheLeft) {
  // tall letters first, then dots on the baseline: rotated counter-clockwise, the tall part is
  // at the bottom and reaches further left (the glyph tops point left)
  Canvas c(60, 200);
  thread_font().draw_vertical(c.view(), 30, 100, "llll.....", 20, kBlack);
  const Box b = ink_box(c);
  ASSERT_FALSE(b.empty());
  const int mid = (b.y0 + b.y1) / 2;
  int left_bottom = 1 << 30, left_top = 1 << 30;
  for (int y = b.y0; y <= b.y1; ++y)
    for (int x = b.x0; x <= b.x1; ++x)
      if (c.inked(x, y)) {
        int &m = y > mid ? left_bottom : left_top;
        m = std::min(m, x);
      }
  EXPECT_LT(left_bottom + 5, left_top);
}

TEST(Font, ThreadFontIsPerThread) {
  const Font *main_font = &thread_font();
  EXPECT_EQ(main_font, &thread_font());
  const Font *other = nullptr;
  int width = 0;
  std::thread t([&] {
    other = &thread_font();
    width = thread_font().measure("wingbeat", 16).width;
  });
  t.join();
  EXPECT_NE(other, main_font);
  EXPECT_EQ(width, thread_font().measure("wingbeat", 16).width);
}

} // namespace
} // namespace wb::render
