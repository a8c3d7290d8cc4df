#include "render/png.hpp"

#include "core/error.hpp"

#include <csetjmp>
#include <cstring>
#include <png.h>
#include <vector>

namespace wb::render {

namespace {

void append(png_structp png, png_bytep data, png_size_t n) {
  auto *out = static_cast<std::string *>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char *>(data), n);
}
void no_flush(png_structp) {}

// libpng's messages go into the SimError instead of stderr; the error handler must not
// return, so it jumps back to the setjmp of the caller
void on_png_error(png_structp png, png_const_charp message) {
  if (auto *out = static_cast<std::string *>(png_get_error_ptr(png)))
    *out = message ? message : "unknown libpng error";
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

struct Reader {
  const std::string *in;
  std::size_t at = 0;
};
void read_from(png_structp png, png_bytep data, png_size_t n) {
  auto *r = static_cast<Reader *>(png_get_io_ptr(png));
  if (r->at + n > r->in->size())
    png_error(png, "truncated PNG");
  std::memcpy(data, r->in->data() + r->at, n);
  r->at += n;
}

} // namespace

std::string encode_png(const std::uint8_t *rgba, int width, int height) {
  std::string out;
  std::string error;
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw SimError(ErrorKind::kIo, "", "libpng could not allocate a writer");
  }
  std::vector<std::uint8_t> row(std::size_t(width) * 3);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw SimError(ErrorKind::kIo, "", "libpng failed to encode the image: " + error);
  }
  png_set_write_fn(png, &out, append, no_flush);
  // zlib level 3 with the UP filter alone: 9.0 ms for a 1200x800 line plot against 38 ms for
  // libpng's default (level 6, the filter chosen per row among all five) and 13.6 ms for
  // SUB|UP, for 12 % more bytes than the default (docs/PERFORMANCE.md "Plots"); plots are
  // flat areas and horizontal runs, which UP predicts well, and one filter skips the per-row
  // filter search
  png_set_compression_level(png, 3);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t *src = rgba + std::size_t(y) * std::size_t(width) * 4;
    for (int x = 0; x < width; ++x) {
      row[std::size_t(x) * 3 + 0] = src[x * 4 + 0];
      row[std::size_t(x) * 3 + 1] = src[x * 4 + 1];
      row[std::size_t(x) * 3 + 2] = src[x * 4 + 2];
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

DecodedPng decode_png(const std::string &bytes) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8))
    throw SimError(ErrorKind::kInvalidInput, "", "not a PNG file");
  std::string error;
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, on_png_error, on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw SimError(ErrorKind::kIo, "", "libpng could not allocate a reader");
  }
  DecodedPng out;
  Reader reader{&bytes};
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw SimError(ErrorKind::kInvalidInput, "", "corrupt PNG file: " + error);
  }
  png_set_read_fn(png, &reader, read_from);
  // the header's size is believed only up to the largest plot: the rows are allocated from it
  png_set_user_limits(png, 16384, 16384);
  png_read_info(png, info);
  png_set_expand(png);
  png_set_strip_16(png);
  png_set_gray_to_rgb(png);
  png_set_add_alpha(png, 0xFF, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  out.width = int(png_get_image_width(png, info));
  out.height = int(png_get_image_height(png, info));
  out.rgba.resize(std::size_t(out.width) * std::size_t(out.height) * 4);
  rows.resize(std::size_t(out.height));
  for (int y = 0; y < out.height; ++y)
    rows[std::size_t(y)] =
        reinterpret_cast<png_bytep>(out.rgba.data()) + std::size_t(y) * std::size_t(out.width) * 4;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return out;
}

} // namespace wb::render
