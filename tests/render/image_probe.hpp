#pragma once
// Pixel probes shared by the render tests: colour distances, counts over rectangles, the plot
// frame found from its 1 px ink lines, and image comparison with a tolerance.
#include "render/png.hpp"
#include "render/renderer.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace wb::render::probe {

inline constexpr Rgba kInk{33, 33, 33, 255}; // axes, frame and text (renderer.cpp)

inline Rgba at(const Image &img, int x, int y) {
  const std::uint8_t *p =
      img.rgba.data() + (std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * 4;
  return {p[0], p[1], p[2], p[3]};
}

// the largest difference of one of r, g, b
inline int distance(Rgba a, Rgba b) {
  return std::max({std::abs(int(a.r) - int(b.r)), std::abs(int(a.g) - int(b.g)),
                   std::abs(int(a.b) - int(b.b))});
}
inline bool near(Rgba a, Rgba b, int tolerance) { return distance(a, b) <= tolerance; }
inline bool is_white(Rgba c) { return c.r == 255 && c.g == 255 && c.b == 255; }
inline bool is_dark(Rgba c) { return c.r < 90 && c.g < 90 && c.b < 90; }

struct Rect { // half open: [x0, x1) x [y0, y1), clipped to the image
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

inline int count(const Image &img, Rect r, const std::function<bool(Rgba)> &pred) {
  int n = 0;
  for (int y = std::max(0, r.y0); y < std::min(img.height, r.y1); ++y)
    for (int x = std::max(0, r.x0); x < std::min(img.width, r.x1); ++x)
      n += pred(at(img, x, y)) ? 1 : 0;
  return n;
}
inline int count_near(const Image &img, Rect r, Rgba c, int tolerance) {
  return count(img, r, [&](Rgba p) { return near(p, c, tolerance); });
}
inline Rect whole(const Image &img) { return {0, 0, img.width, img.height}; }

// the plot frame: the first and last rows with a horizontal ink run of at least 30 % of the
// width, the first column with a vertical ink run of 30 % of the height, and the column at the
// end of the top row's run (the colour bar frame is separated from it by a gap)
struct Frame {
  bool found = false;
  int left = 0, top = 0, right = 0, bottom = 0; // the ink rows and columns themselves
  Rect inside() const { return {left + 1, top + 1, right, bottom}; }
  int width() const { return right - left - 1; }
  int height() const { return bottom - top - 1; }
};

inline Frame find_frame(const Image &img) {
  auto ink = [&](int x, int y) { return at(img, x, y) == kInk; };
  auto longest_row_run = [&](int y) {
    int best = 0, run = 0;
    for (int x = 0; x < img.width; ++x) {
      run = ink(x, y) ? run + 1 : 0;
      best = std::max(best, run);
    }
    return best;
  };
  auto longest_column_run = [&](int x) {
    int best = 0, run = 0;
    for (int y = 0; y < img.height; ++y) {
      run = ink(x, y) ? run + 1 : 0;
      best = std::max(best, run);
    }
    return best;
  };
  Frame f;
  f.top = f.bottom = f.left = -1;
  for (int y = 0; y < img.height; ++y)
    if (longest_row_run(y) >= img.width * 3 / 10) {
      if (f.top < 0)
        f.top = y;
      f.bottom = y;
    }
  for (int x = 0; x < img.width && f.left < 0; ++x)
    if (longest_column_run(x) >= img.height * 3 / 10)
      f.left = x;
  if (f.top < 0 || f.left < 0 || f.bottom <= f.top)
    return f;
  // the end of the top row's run; GL may leave out the corner pixel of the line loop, so the
  // right side is the column at or just after it with a long vertical run
  int end = f.left;
  while (end + 1 < img.width && ink(end + 1, f.top))
    ++end;
  f.right = -1;
  for (int x = end; x <= std::min(end + 1, img.width - 1) && f.right < 0; ++x)
    if (longest_column_run(x) >= img.height * 3 / 10)
      f.right = x;
  f.found = f.right > f.left + 10;
  return f;
}

struct Comparison {
  bool same_size = false;
  double mean_abs = 0;      // mean absolute difference per r, g, b channel
  double fraction_over = 0; // pixels where some channel differs by more than the threshold
  int max_channel = 0;
};

inline Comparison compare(const Image &a, const Image &b, int threshold = 48) {
  Comparison c;
  c.same_size = a.width == b.width && a.height == b.height;
  if (!c.same_size)
    return c;
  double sum = 0;
  long over = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const Rgba p = at(a, x, y), q = at(b, x, y);
      sum += std::abs(int(p.r) - int(q.r)) + std::abs(int(p.g) - int(q.g)) +
             std::abs(int(p.b) - int(q.b));
      const int d = distance(p, q);
      over += d > threshold ? 1 : 0;
      c.max_channel = std::max(c.max_channel, d);
    }
  const double n = double(a.width) * double(a.height);
  c.mean_abs = sum / (3 * n);
  c.fraction_over = double(over) / n;
  return c;
}

inline Image from_png(const std::string &bytes) {
  const DecodedPng d = decode_png(bytes);
  Image img;
  img.width = d.width;
  img.height = d.height;
  img.rgba.assign(d.rgba.begin(), d.rgba.end());
  return img;
}

inline std::string to_png(const Image &img) {
  return encode_png(img.rgba.data(), img.width, img.height);
}

inline std::string read_file(const std::filesystem::path &p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_file(const std::filesystem::path &p, const std::string &bytes) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

} // namespace wb::render::probe
