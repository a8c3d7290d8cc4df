#pragma once
// PNG encoding through libpng, in memory. Deterministic: no time or text chunks, fixed zlib
// settings, so the same pixels give the same bytes.
#include <cstdint>
#include <string>

namespace wb::render {

// RGBA pixels (row 0 at the top) -> PNG bytes, written as 8-bit RGB (plots are opaque);
// throws SimError(kIo) when libpng fails
std::string encode_png(const std::uint8_t *rgba, int width, int height);

struct DecodedPng {
  int width = 0, height = 0;
  std::string rgba; // width * height * 4 bytes
};
// for tests and the image-compare tool; throws SimError(kInvalidInput) on a bad PNG
DecodedPng decode_png(const std::string &bytes);

} // namespace wb::render
