// PNG encoding and decoding in memory (render/png.hpp).
#include "render/png.hpp"

#include "core/error.hpp"

#include <cstdint>
#include <gtest/gtest.h>
#include <string>
#include <vector>

namespace wb::render {
namespace {

// deterministic pseudo-random opaque RGBA (every byte value occurs)
std::vector<std::uint8_t> noise(int w, int h, std::uint32_t seed, std::uint8_t alpha = 255) {
  std::vector<std::uint8_t> px(std::size_t(w) * std::size_t(h) * 4);
  std::uint32_t s = seed;
  for (std::size_t i = 0; i < px.size(); ++i) {
    s = s * 1664525u + 1013904223u;
    px[i] = (i % 4 == 3) ? alpha : std::uint8_t(s >> 24);
  }
  return px;
}

std::uint32_t be32(const std::string &b, std::size_t at) {
  return std::uint32_t(std::uint8_t(b[at])) << 24 | std::uint32_t(std::uint8_t(b[at + 1])) << 16 |
         std::uint32_t(std::uint8_t(b[at + 2])) << 8 | std::uint32_t(std::uint8_t(b[at + 3]));
}

void append_be32(std::string &s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k)
    s.push_back(char((v >> (8 * k)) & 0xFF));
}

// CRC-32 of PNG chunks (ISO 3309, as in zlib's crc32)
std::uint32_t crc32_of(const std::string &bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (char ch : bytes) {
    c ^= std::uint8_t(ch);
    for (int k = 0; k < 8; ++k)
      c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

void append_chunk(std::string &png, const char *type, const std::string &data) {
  append_be32(png, std::uint32_t(data.size()));
  const std::string typed = std::string(type, 4) + data;
  png += typed;
  append_be32(png, crc32_of(typed));
}

// a well-formed PNG header claiming width x height RGB pixels, with an empty image stream
std::string claimed_size_png(std::uint32_t width, std::uint32_t height) {
  std::string png = "\x89PNG\r\n\x1a\n", ihdr;
  append_be32(ihdr, width);
  append_be32(ihdr, height);
  ihdr += std::string("\x08\x02\x00\x00\x00", 5); // 8 bit RGB, no interlace
  append_chunk(png, "IHDR", ihdr);
  append_chunk(png, "IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8));
  append_chunk(png, "IEND", "");
  return png;
}

void expect_invalid(const std::string &bytes, const char *what) {
  try {
    decode_png(bytes);
    ADD_FAILURE() << what << ": no exception";
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidInput) << what;
  } catch (const std::exception &e) {
    ADD_FAILURE() << what << ": " << e.what() << " is not a SimError";
  }
}

TEST(Png, RoundTripIsLosslessForOpaquePixels) {
  for (auto [w, h] : {std::pair{1, 1}, std::pair{7, 3}, std::pair{64, 48}, std::pair{301, 17}}) {
    const auto px = noise(w, h, std::uint32_t(w * 131 + h));
    const DecodedPng d = decode_png(encode_png(px.data(), w, h));
    ASSERT_EQ(d.width, w);
    ASSERT_EQ(d.height, h);
    ASSERT_EQ(d.rgba.size(), px.size());
    EXPECT_TRUE(d.rgba == std::string(px.begin(), px.end())) << w << "x" << h;
  }
}

TEST(Png, WrittenAsRgbSoAlphaIsDroppedAndColoursKept) {
  const auto px = noise(16, 9, 5, 77);
  const std::string bytes = encode_png(px.data(), 16, 9);
  // IHDR: width, height, bit depth 8, colour type 2 (RGB)
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(be32(bytes, 16), 16u);
  EXPECT_EQ(be32(bytes, 20), 9u);
  EXPECT_EQ(int(bytes[24]), 8);
  EXPECT_EQ(int(bytes[25]), 2);
  const DecodedPng d = decode_png(bytes);
  for (std::size_t i = 0; i < px.size(); ++i)
    ASSERT_EQ(std::uint8_t(d.rgba[i]), i % 4 == 3 ? 255 : px[i]) << "byte " << i;
}

TEST(Png, SamePixelsGiveTheSameBytes) {
  const auto px = noise(120, 80, 42);
  const std::string a = encode_png(px.data(), 120, 80), b = encode_png(px.data(), 120, 80);
  EXPECT_TRUE(a == b);
  auto other = px;
  other[4 * 500] ^= 1;
  EXPECT_FALSE(encode_png(other.data(), 120, 80) == a);
}

TEST(Png, NoTimeOrTextChunks) {
  const auto px = noise(10, 10, 1);
  const std::string b = encode_png(px.data(), 10, 10);
  EXPECT_EQ(b.substr(0, 8), "\x89PNG\r\n\x1a\n");
  // walk the chunks: IHDR, IDAT..., IEND only
  std::size_t at = 8;
  std::vector<std::string> types;
  while (at + 8 <= b.size()) {
    const std::uint32_t len = be32(b, at);
    types.push_back(b.substr(at + 4, 4));
    at += 12 + len;
  }
  EXPECT_EQ(at, b.size());
  ASSERT_GE(types.size(), 3u);
  EXPECT_EQ(types.front(), "IHDR");
  EXPECT_EQ(types.back(), "IEND");
  for (std::size_t i = 1; i + 1 < types.size(); ++i)
    EXPECT_EQ(types[i], "IDAT");
}

TEST(Png, FlatImagesCompressWell) {
  std::vector<std::uint8_t> white(400 * 300 * 4, 255);
  EXPECT_LT(encode_png(white.data(), 400, 300).size(), 4000u);
}

TEST(Png, GarbageIsInvalidInput) {
  expect_invalid("", "empty");
  expect_invalid("not a png at all", "text");
  expect_invalid(std::string(4096, '\0'), "zeros");
  expect_invalid("\x89PNG\r\n\x1a\n", "signature only");
}

TEST(Png, TruncatedAndCorruptFilesAreInvalidInput) {
  const auto px = noise(50, 40, 9);
  const std::string good = encode_png(px.data(), 50, 40);
  expect_invalid(good.substr(0, 20), "cut in IHDR");
  expect_invalid(good.substr(0, good.size() / 2), "cut in IDAT");
  std::string bad_crc = good;
  bad_crc[29] ^= 0x55; // inside the IHDR CRC
  expect_invalid(bad_crc, "IHDR CRC");
  std::string bad_data = good;
  for (std::size_t i = 45; i < 80 && i < bad_data.size(); ++i) // zlib stream of the IDAT
    bad_data[i] = char(0xA5);
  expect_invalid(bad_data, "IDAT contents");
}

TEST(Png, HeaderWithoutPixelDataIsInvalidInput) {
  const std::string png = claimed_size_png(3, 2);
  // the hand-made file is valid up to the image data (the CRCs are right)...
  const auto px = noise(3, 2, 7);
  EXPECT_EQ(png.substr(0, 33), encode_png(px.data(), 3, 2).substr(0, 33));
  // ...which is empty
  expect_invalid(png, "3 x 2 without pixel data");
}

// Regression (found by this suite): decode_png allocates
// width * height * 4 bytes as the header says before reading any pixel, so a 70-byte file
// claiming 1000000 x 1000000 px (libpng's default limit) throws std::bad_alloc instead of
// SimError, and one claiming 20000 x 20000 px zero-fills 1.6 GB first. The fix limits the
// size with png_set_user_limits. Skipped under AddressSanitizer, which aborts on the
// allocation instead of throwing.
TEST(Png, HugeClaimedSizeIsRejectedBeforeAllocating) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ASan aborts on the 4 TB allocation that decode_png attempts";
#else
  expect_invalid(claimed_size_png(1000000, 1000000), "1000000 x 1000000 px claimed");
#endif
}

} // namespace
} // namespace wb::render
