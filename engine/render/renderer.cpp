#include "render/renderer.hpp"

#include "core/error.hpp"
#include "render/font.hpp"
#include "render/gl_context.hpp"
#include "render/png.hpp"
#include "render/ticks.hpp"

#include <GL/gl.h>
#include <algorithm>
#include <cmath>
#include <limits>

namespace wb::render {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const Rgba kInk{33, 33, 33, 255};       // axes and text
const Rgba kSubtle{110, 110, 110, 255}; // footnote
const Rgba kGrid{228, 228, 228, 255};
const Rgba kBand{0, 0, 0, 22};        // downstroke shading
const Rgba kMask{150, 150, 150, 255}; // bodies in fields
const Rgba kNaN{200, 200, 200, 255};

struct Sizes {
  int title, label, tick, legend, foot, pad, tick_len;
};

Sizes sizes_for(int w, int h) {
  const double s = std::clamp(std::min(w / 1200.0, h / 800.0), 0.45, 3.0);
  auto px = [s](double v) { return std::max(7, int(std::lround(v * s))); };
  return {px(24), px(19), px(16), px(16), px(13), px(14), px(7)};
}

struct LegendEntry {
  enum Kind { kLine, kPatch } kind = kLine;
  Rgba color;
  bool dashed = false, draw_line = true;
  Marker marker = Marker::kNone;
  std::string label;
};

// data -> pixel mapping of the plot area
struct Frame {
  double L = 0, T = 0, W = 1, H = 1;     // plot area in px
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1; // data range
  double px(double x) const { return L + (x - x0) / (x1 - x0) * W; }
  double py(double y) const { return T + (y1 - y) / (y1 - y0) * H; }
};

void color(Rgba c) { glColor4ub(c.r, c.g, c.b, c.a); }

void fill_rect(double x0, double y0, double x1, double y1, Rgba c) {
  color(c);
  glBegin(GL_TRIANGLE_STRIP);
  glVertex2d(x0, y0);
  glVertex2d(x1, y0);
  glVertex2d(x0, y1);
  glVertex2d(x1, y1);
  glEnd();
}

void stroke_rect(double x0, double y0, double x1, double y1, Rgba c, float w) {
  color(c);
  glLineWidth(w);
  glBegin(GL_LINE_LOOP);
  glVertex2d(x0, y0);
  glVertex2d(x1, y0);
  glVertex2d(x1, y1);
  glVertex2d(x0, y1);
  glEnd();
}

void segment(double x0, double y0, double x1, double y1) {
  glVertex2d(x0, y0);
  glVertex2d(x1, y1);
}

void draw_marker(Marker m, double x, double y, double size, Rgba c) {
  const double r = size / 2;
  color(c);
  switch (m) {
  case Marker::kNone:
    return;
  case Marker::kCircle:
    glBegin(GL_TRIANGLE_FAN);
    glVertex2d(x, y);
    for (int k = 0; k <= 16; ++k) {
      const double a = 2 * M_PI * k / 16;
      glVertex2d(x + r * std::cos(a), y + r * std::sin(a));
    }
    glEnd();
    return;
  case Marker::kSquare:
    fill_rect(x - r * 0.9, y - r * 0.9, x + r * 0.9, y + r * 0.9, c);
    return;
  case Marker::kTriangle:
    glBegin(GL_TRIANGLES);
    glVertex2d(x, y - r * 1.15);
    glVertex2d(x - r * 1.1, y + r * 0.8);
    glVertex2d(x + r * 1.1, y + r * 0.8);
    glEnd();
    return;
  case Marker::kDiamond:
    glBegin(GL_TRIANGLE_FAN);
    glVertex2d(x, y - r * 1.2);
    glVertex2d(x + r, y);
    glVertex2d(x, y + r * 1.2);
    glVertex2d(x - r, y);
    glEnd();
    return;
  case Marker::kCross:
    glLineWidth(2.0f);
    glBegin(GL_LINES);
    segment(x - r, y - r, x + r, y + r);
    segment(x - r, y + r, x + r, y - r);
    glEnd();
    return;
  }
}

void set_dash(bool dashed) {
  if (dashed) {
    glEnable(GL_LINE_STIPPLE);
    glLineStipple(2, 0x0FFF); // 24 px dash, 8 px gap: reads as dashed in a legend sample too
  } else {
    glDisable(GL_LINE_STIPPLE);
  }
}

// Points of one pixel column of a dense polyline: its first, lowest, highest and last point
// (the M4 aggregation of Jugel et al. 2014, "M4: a visualization-oriented time series data
// aggregation"). A line through these four per column draws the same pixels as one through
// every point, so a 10,000-point curve costs about 4 points per column of the plot.
struct ColumnPoints {
  bool active = false;
  long column = 0;
  std::size_t first = 0, low = 0, high = 0, last = 0;
  float ly = 0, hy = 0; // pixel y of low (the largest pixel y) and high (the smallest)
};

// a polyline through finite points; NaN or inf breaks it
void draw_polyline(const Frame &f, const Line &ln, std::vector<float> &buf) {
  const std::size_t n = std::min(ln.x.size(), ln.y.size());
  const bool decimate = ln.aggregate && double(n) > 4 * f.W;
  auto flush = [&]() {
    if (buf.size() >= 4) {
      glVertexPointer(2, GL_FLOAT, 0, buf.data());
      glDrawArrays(GL_LINE_STRIP, 0, GLsizei(buf.size() / 2));
    }
    buf.clear();
  };
  auto point = [&](std::size_t i) {
    buf.push_back(float(f.px(ln.x[i])));
    buf.push_back(float(f.py(ln.y[i])));
  };
  ColumnPoints col;
  auto emit = [&]() { // the column's points in their original order, each once
    if (!col.active)
      return;
    std::size_t idx[4] = {col.first, col.low, col.high, col.last};
    std::sort(idx, idx + 4);
    for (int k = 0; k < 4; ++k)
      if (k == 0 || idx[k] != idx[k - 1])
        point(idx[k]);
    col.active = false;
  };
  buf.clear();
  glEnableClientState(GL_VERTEX_ARRAY);
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(ln.x[i]) || !std::isfinite(ln.y[i])) {
      emit();
      flush();
      continue;
    }
    if (!decimate) {
      point(i);
      continue;
    }
    const double x = f.px(ln.x[i]);
    const auto y = float(f.py(ln.y[i]));
    const long c = long(std::floor(x));
    if (col.active && c != col.column)
      emit();
    if (!col.active) {
      col = {true, c, i, i, i, i, y, y};
      continue;
    }
    col.last = i;
    if (y > col.ly) {
      col.low = i;
      col.ly = y;
    }
    if (y < col.hy) {
      col.high = i;
      col.hy = y;
    }
  }
  emit();
  flush();
  glDisableClientState(GL_VERTEX_ARRAY);
}

// the area between the curve and y = 0 where the curve is below zero
void shade_negative(const Frame &f, const Line &ln, Rgba c) {
  const std::size_t n = std::min(ln.x.size(), ln.y.size());
  color(c);
  glBegin(GL_TRIANGLES);
  auto quad = [&](double xa, double ya, double xb, double yb) {
    const double z = f.py(0);
    glVertex2d(f.px(xa), z);
    glVertex2d(f.px(xa), f.py(ya));
    glVertex2d(f.px(xb), f.py(yb));
    glVertex2d(f.px(xa), z);
    glVertex2d(f.px(xb), f.py(yb));
    glVertex2d(f.px(xb), z);
  };
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double xa = ln.x[i], ya = ln.y[i], xb = ln.x[i + 1], yb = ln.y[i + 1];
    if (!std::isfinite(xa) || !std::isfinite(ya) || !std::isfinite(xb) || !std::isfinite(yb))
      continue;
    if (ya >= 0 && yb >= 0)
      continue;
    if (ya < 0 && yb < 0) {
      quad(xa, ya, xb, yb);
    } else { // crosses zero between the samples
      const double xc = xa + (xb - xa) * ya / (ya - yb);
      if (ya < 0)
        quad(xa, ya, xc, 0);
      else
        quad(xc, 0, xb, yb);
    }
  }
  glEnd();
}

struct FieldRange {
  double vmin = 0, vmax = 1;
};

FieldRange field_range(const Field &fd) {
  double lo = kInf, hi = -kInf;
  for (double v : fd.values)
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!std::isfinite(lo)) {
    lo = 0;
    hi = 1;
  }
  if (fd.map == Colormap::kDiverging) {
    const double m = std::max(std::abs(lo), std::abs(hi));
    lo = -m;
    hi = m;
  }
  if (fd.vmin)
    lo = *fd.vmin;
  if (fd.vmax)
    hi = *fd.vmax;
  if (!(hi > lo)) {
    const double d = lo == 0 ? 1 : std::abs(lo) * 0.1;
    lo -= d;
    hi += d;
  }
  return {lo, hi};
}

Rgba level_color(const Field &fd, const FieldRange &r, double v) {
  const int levels = std::max(1, fd.levels);
  int k = int(std::floor((v - r.vmin) / (r.vmax - r.vmin) * levels));
  k = std::clamp(k, 0, levels - 1);
  return colormap(fd.map, (k + 0.5) / levels);
}

void check_field(const Field &fd) {
  const std::size_t n = std::size_t(std::max(fd.nx, 0)) * std::size_t(std::max(fd.ny, 0));
  if (fd.nx < 2 || fd.ny < 2 || fd.values.size() != n)
    throw SimError(ErrorKind::kInvalidInput, "", "a field needs nx, ny >= 2 and nx * ny values");
  if (!fd.mask.empty() && fd.mask.size() != n)
    throw SimError(ErrorKind::kInvalidInput, "", "a field mask needs nx * ny entries");
  if ((!fd.u.empty() || !fd.v.empty()) && (fd.u.size() != n || fd.v.size() != n))
    throw SimError(ErrorKind::kInvalidInput, "", "field arrows need nx * ny values of u and v");
  if (!(fd.x1 > fd.x0) || !(fd.y1 > fd.y0))
    throw SimError(ErrorKind::kInvalidInput, "", "a field needs x1 > x0 and y1 > y0");
}

// filled contours of the bilinear interpolant, rasterized per pixel of the plot area into a
// texture, with the body mask on top
void draw_field(const Frame &f, const Field &fd, const FieldRange &r,
                std::vector<std::uint8_t> &tex) {
  const int tw = std::max(1, int(std::lround(f.W))), th = std::max(1, int(std::lround(f.H)));
  tex.assign(std::size_t(tw) * std::size_t(th) * 4, 0);
  const double sx = (fd.nx - 1) / (fd.x1 - fd.x0), sy = (fd.ny - 1) / (fd.y1 - fd.y0);
  for (int j = 0; j < th; ++j) {
    const double y = f.y1 - (j + 0.5) / th * (f.y1 - f.y0);
    const double gy = (y - fd.y0) * sy;
    if (gy < 0 || gy > fd.ny - 1)
      continue;
    const int j0 = std::min(int(gy), fd.ny - 2);
    const double ty = gy - j0;
    for (int i = 0; i < tw; ++i) {
      const double x = f.x0 + (i + 0.5) / tw * (f.x1 - f.x0);
      const double gx = (x - fd.x0) * sx;
      if (gx < 0 || gx > fd.nx - 1)
        continue;
      const int i0 = std::min(int(gx), fd.nx - 2);
      const double tx = gx - i0;
      const std::size_t a = std::size_t(j0) * std::size_t(fd.nx) + std::size_t(i0);
      const std::size_t b = a + 1, c = a + std::size_t(fd.nx), d = c + 1;
      auto bil = [&](double va, double vb, double vc, double vd) {
        return (va * (1 - tx) + vb * tx) * (1 - ty) + (vc * (1 - tx) + vd * tx) * ty;
      };
      Rgba col;
      if (!fd.mask.empty() &&
          bil(fd.mask[a] != 0, fd.mask[b] != 0, fd.mask[c] != 0, fd.mask[d] != 0) >= 0.5) {
        col = kMask;
      } else {
        const double v = bil(fd.values[a], fd.values[b], fd.values[c], fd.values[d]);
        col = std::isfinite(v) ? level_color(fd, r, v) : kNaN;
      }
      std::uint8_t *p = &tex[(std::size_t(j) * std::size_t(tw) + std::size_t(i)) * 4];
      p[0] = col.r;
      p[1] = col.g;
      p[2] = col.b;
      p[3] = 255;
    }
  }
  GLuint id = 0;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, tw, th, 0, GL_RGBA, GL_UNSIGNED_BYTE, tex.data());
  glEnable(GL_TEXTURE_2D);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
  glColor4ub(255, 255, 255, 255);
  glBegin(GL_TRIANGLE_STRIP);
  glTexCoord2d(0, 0);
  glVertex2d(f.L, f.T);
  glTexCoord2d(1, 0);
  glVertex2d(f.L + tw, f.T);
  glTexCoord2d(0, 1);
  glVertex2d(f.L, f.T + th);
  glTexCoord2d(1, 1);
  glVertex2d(f.L + tw, f.T + th);
  glEnd();
  glDisable(GL_TEXTURE_2D);
  glDeleteTextures(1, &id);

  if (fd.u.empty())
    return;
  // arrows every `stride` nodes, the largest as long as the node spacing
  const int stride = std::max(1, fd.arrow_stride);
  double umax = 0;
  for (std::size_t k = 0; k < fd.u.size(); ++k)
    if (std::isfinite(fd.u[k]) && std::isfinite(fd.v[k]))
      umax = std::max(umax, std::hypot(fd.u[k], fd.v[k]));
  if (!(umax > 0))
    return;
  const double spacing_px = std::min(stride * f.W / (fd.nx - 1) * (fd.x1 - fd.x0) / (f.x1 - f.x0),
                                     stride * f.H / (fd.ny - 1) * (fd.y1 - fd.y0) / (f.y1 - f.y0));
  const double scale = 0.9 * spacing_px / umax;
  color(Rgba{20, 20, 20, 200});
  glLineWidth(1.2f);
  glBegin(GL_LINES);
  for (int j = stride / 2; j < fd.ny; j += stride)
    for (int i = stride / 2; i < fd.nx; i += stride) {
      const std::size_t k = std::size_t(j) * std::size_t(fd.nx) + std::size_t(i);
      if (!fd.mask.empty() && fd.mask[k])
        continue;
      const double u = fd.u[k], v = fd.v[k];
      if (!std::isfinite(u) || !std::isfinite(v) || std::hypot(u, v) < umax * 1e-3)
        continue;
      const double x = f.px(fd.x0 + i / sx), y = f.py(fd.y0 + j / sy);
      const double dx = u * scale, dy = -v * scale; // pixel y points down
      const double len = std::hypot(dx, dy), hx = dx / len, hy = dy / len;
      const double head = std::min(6.0, 0.35 * len);
      segment(x, y, x + dx, y + dy);
      segment(x + dx, y + dy, x + dx - head * (hx * 0.87 - hy * 0.5),
              y + dy - head * (hy * 0.87 + hx * 0.5));
      segment(x + dx, y + dy, x + dx - head * (hx * 0.87 + hy * 0.5),
              y + dy - head * (hy * 0.87 - hx * 0.5));
    }
  glEnd();
}

void data_range(const Figure &fig, double &x0, double &x1, double &y0, double &y1) {
  x0 = y0 = kInf;
  x1 = y1 = -kInf;
  auto addx = [&](double v) {
    if (std::isfinite(v)) {
      x0 = std::min(x0, v);
      x1 = std::max(x1, v);
    }
  };
  auto addy = [&](double v) {
    if (std::isfinite(v)) {
      y0 = std::min(y0, v);
      y1 = std::max(y1, v);
    }
  };
  for (const auto &ln : fig.lines) {
    const std::size_t n = std::min(ln.x.size(), ln.y.size());
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(ln.x[i]) && std::isfinite(ln.y[i])) {
        addx(ln.x[i]);
        addy(ln.y[i]);
      }
    if (ln.shade_negative)
      addy(0);
  }
  for (const auto &s : fig.segments)
    for (std::size_t i = 0; i < s.x0.size(); ++i) {
      addx(s.x0[i]);
      addx(s.x1[i]);
      addy(s.y0[i]);
      addy(s.y1[i]);
    }
  if (fig.field) {
    addx(fig.field->x0);
    addx(fig.field->x1);
    addy(fig.field->y0);
    addy(fig.field->y1);
  }
  for (const auto &a : fig.annotations) {
    addx(a.x);
    addy(a.y);
  }
  if (fig.zero_lines) {
    addx(0);
    addy(0);
  }
  if (!std::isfinite(x0)) {
    x0 = 0;
    x1 = 1;
  }
  if (!std::isfinite(y0)) {
    y0 = 0;
    y1 = 1;
  }
}

int text_height(Font &font, int size) {
  const TextExtent e = font.measure("Ag", size);
  return e.ascent + e.descent;
}

void draw_figure(const Figure &fig, GlContext &ctx) {
  const int W = fig.width_px, H = fig.height_px;
  Font &font = thread_font();
  const Sizes sz = sizes_for(W, H);

  // ranges
  double x0, x1, y0, y1;
  data_range(fig, x0, x1, y0, y1);
  const bool field_only = fig.field && fig.lines.empty() && fig.segments.empty();
  if (!field_only) {
    const double pad = 0.04 * (y1 - y0);
    y0 -= pad;
    y1 += pad;
    nice_range(y0, y1, 6);
    if (!fig.x.min && !fig.x.max) {
      const double xpad = 0.04 * (x1 - x0);
      x0 -= xpad;
      x1 += xpad;
      if (!fig.equal_aspect)
        nice_range(x0, x1, 8);
    }
  }
  if (fig.x.min)
    x0 = *fig.x.min;
  if (fig.x.max)
    x1 = *fig.x.max;
  if (fig.y.min)
    y0 = *fig.y.min;
  if (fig.y.max)
    y1 = *fig.y.max;
  if (!(x1 > x0)) {
    x0 -= 0.5;
    x1 += 0.5;
  }
  if (!(y1 > y0)) {
    y0 -= 0.5;
    y1 += 0.5;
  }

  // legend entries
  std::vector<LegendEntry> legend;
  if (!fig.bands.empty() && !fig.band_label.empty())
    legend.push_back({LegendEntry::kPatch, kBand, false, false, Marker::kNone, fig.band_label});
  if (!fig.regions.empty() && !fig.region_label.empty())
    legend.push_back({LegendEntry::kPatch, fig.regions.front().color, false, false, Marker::kNone,
                      fig.region_label});
  for (const auto &ln : fig.lines) {
    if (!ln.label.empty())
      legend.push_back(
          {LegendEntry::kLine, ln.color, ln.dashed, ln.draw_line, ln.marker, ln.label});
    if (ln.shade_negative && !ln.negative_label.empty())
      legend.push_back({LegendEntry::kPatch, with_alpha(ln.color, 80), false, false, Marker::kNone,
                        ln.negative_label});
  }
  for (const auto &s : fig.segments)
    if (!s.label.empty())
      legend.push_back({LegendEntry::kLine, s.color, false, true,
                        s.dot_at_start ? Marker::kCircle : Marker::kNone, s.label});

  // layout
  const int th_title = fig.title.empty() ? 0 : text_height(font, sz.title);
  const int th_label = text_height(font, sz.label), th_tick = text_height(font, sz.tick);
  const int th_foot = fig.footnote.empty() ? 0 : text_height(font, sz.foot);
  const int sample_w = int(3.2 * sz.legend);
  int legend_w = 0;
  for (const auto &e : legend)
    legend_w = std::max(legend_w, font.measure(e.label, sz.legend).width);
  if (!legend.empty())
    legend_w += sample_w + 3 * sz.pad / 2 + sz.pad / 2;
  FieldRange fr;
  Ticks cb_ticks;
  int cb_w = 0;
  const int cb_bar = std::max(12, int(1.4 * sz.legend));
  if (fig.field) {
    check_field(*fig.field);
    fr = field_range(*fig.field);
    cb_ticks = nice_ticks(fr.vmin, fr.vmax, 6);
    int lw = 0;
    for (const auto &l : cb_ticks.labels)
      lw = std::max(lw, font.measure(l, sz.tick).width);
    cb_w = sz.pad + cb_bar + sz.tick_len + 4 + lw + sz.pad / 2 +
           (fig.field->colorbar_label.empty() ? 0 : th_label + sz.pad / 2);
  }

  // y ticks decide the left margin; x ticks need the plot width: estimate, then compute
  const double top = sz.pad + (th_title ? th_title + sz.pad : 0);
  const double bottom = sz.tick_len + 4 + th_tick +
                        (fig.x.label.empty() ? 0 : sz.pad / 2 + th_label) +
                        (th_foot ? sz.pad / 2 + th_foot : 0) + sz.pad;
  const double right = sz.pad * 1.5 + cb_w + (legend.empty() ? 0 : legend_w + sz.pad);
  Frame f;
  f.T = top;
  f.H = std::max(10.0, H - top - bottom);
  f.y0 = y0;
  f.y1 = y1;
  Ticks yt = nice_ticks(y0, y1, std::clamp(int(f.H / 90), 3, 10));
  int ytw = 0;
  for (const auto &l : yt.labels)
    ytw = std::max(ytw, font.measure(l, sz.tick).width);
  f.L = sz.pad + (fig.y.label.empty() ? 0 : th_label + sz.pad / 2) + ytw + sz.tick_len + 6;
  f.W = std::max(10.0, W - f.L - right);
  f.x0 = x0;
  f.x1 = x1;
  if (fig.equal_aspect) {
    const double sx = f.W / (x1 - x0), sy = f.H / (y1 - y0);
    if (sx > sy) {
      const double half = 0.5 * f.W / sy, c = 0.5 * (x0 + x1);
      f.x0 = c - half;
      f.x1 = c + half;
    } else {
      const double half = 0.5 * f.H / sx, c = 0.5 * (y0 + y1);
      f.y0 = c - half;
      f.y1 = c + half;
      yt = nice_ticks(f.y0, f.y1, std::clamp(int(f.H / 90), 3, 10));
    }
  }
  Ticks xt = nice_ticks(f.x0, f.x1, std::clamp(int(f.W / 120), 3, 12));
  auto drop_fractional = [](Ticks &t) {
    if (t.step < 1) {
      Ticks n = t;
      n.values.clear();
      n.labels.clear();
      for (std::size_t i = 0; i < t.values.size(); ++i)
        if (std::abs(t.values[i] - std::round(t.values[i])) < 1e-9) {
          n.values.push_back(t.values[i]);
          n.labels.push_back(tick_label(t.values[i], 1));
        }
      t = n;
    }
  };
  if (fig.x.integer_ticks)
    drop_fractional(xt);
  if (fig.y.integer_ticks)
    drop_fractional(yt);

  // GL state
  glViewport(0, 0, W, H);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, W, H, 0, -1, 1); // pixel coordinates, y down
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_LINE_STIPPLE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glEnable(GL_LINE_SMOOTH);
  glHint(GL_LINE_SMOOTH_HINT, GL_NICEST);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(1, 1, 1, 1);
  glClear(GL_COLOR_BUFFER_BIT);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_FALSE); // plots are opaque: alpha stays 1

  const double pl = f.L, pt = f.T, pr = f.L + f.W, pb = f.T + f.H;
  glEnable(GL_SCISSOR_TEST);
  // the frame's own pixel rows and columns (drawn over later), in window coordinates (y up)
  const int sl = int(std::lround(pl)), st = int(std::lround(pt)), sr = int(std::lround(pr)),
            sb = int(std::lround(pb));
  glScissor(sl, H - 1 - sb, sr - sl + 1, sb - st + 1);
  for (const auto &r : fig.regions)
    fill_rect(f.px(std::max(r.x0, f.x0)), f.py(std::min(r.y1, f.y1)), f.px(std::min(r.x1, f.x1)),
              f.py(std::max(r.y0, f.y0)), r.color);
  for (const auto &b : fig.bands)
    fill_rect(f.px(b.x0), pt, f.px(b.x1), pb, kBand);
  thread_local std::vector<std::uint8_t> tex;
  if (fig.field)
    draw_field(f, *fig.field, fr, tex);
  // grid
  if (!fig.field) {
    color(kGrid);
    glLineWidth(1.0f);
    glBegin(GL_LINES);
    for (double v : xt.values)
      segment(std::round(f.px(v)) + 0.5, pt, std::round(f.px(v)) + 0.5, pb);
    for (double v : yt.values)
      segment(pl, std::round(f.py(v)) + 0.5, pr, std::round(f.py(v)) + 0.5);
    glEnd();
  }
  if (fig.zero_lines) {
    color(Rgba{120, 120, 120, 255});
    glLineWidth(1.0f);
    glBegin(GL_LINES);
    if (f.x0 < 0 && f.x1 > 0)
      segment(std::round(f.px(0)) + 0.5, pt, std::round(f.px(0)) + 0.5, pb);
    if (f.y0 < 0 && f.y1 > 0)
      segment(pl, std::round(f.py(0)) + 0.5, pr, std::round(f.py(0)) + 0.5);
    glEnd();
  }
  for (const auto &ln : fig.lines)
    if (ln.shade_negative)
      shade_negative(f, ln, with_alpha(ln.color, 80));
  thread_local std::vector<float> buf;
  for (const auto &ln : fig.lines) {
    if (ln.draw_line) {
      color(ln.color);
      glLineWidth(ln.width_px);
      set_dash(ln.dashed);
      draw_polyline(f, ln, buf);
      set_dash(false);
    }
    if (ln.marker != Marker::kNone) {
      const std::size_t n = std::min(ln.x.size(), ln.y.size());
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(ln.x[i]) && std::isfinite(ln.y[i]))
          draw_marker(ln.marker, f.px(ln.x[i]), f.py(ln.y[i]), ln.marker_px, ln.color);
    }
  }
  for (const auto &s : fig.segments) {
    color(s.color);
    glLineWidth(s.width_px);
    glBegin(GL_LINES);
    for (std::size_t i = 0; i < s.x0.size(); ++i)
      segment(f.px(s.x0[i]), f.py(s.y0[i]), f.px(s.x1[i]), f.py(s.y1[i]));
    glEnd();
    if (s.dot_at_start)
      for (std::size_t i = 0; i < s.x0.size(); ++i)
        draw_marker(Marker::kCircle, f.px(s.x0[i]), f.py(s.y0[i]), 2.6 * s.width_px + 2, s.color);
  }
  glDisable(GL_SCISSOR_TEST);

  // frame and ticks
  glDisable(GL_LINE_SMOOTH);
  color(kInk);
  glLineWidth(1.0f);
  const double fl = std::round(pl) + 0.5, ft = std::round(pt) + 0.5, fr_ = std::round(pr) + 0.5,
               fb = std::round(pb) + 0.5;
  stroke_rect(fl, ft, fr_, fb, kInk, 1.0f);
  glBegin(GL_LINES);
  for (double v : xt.values) {
    const double x = std::round(f.px(v)) + 0.5;
    segment(x, fb, x, fb + sz.tick_len);
  }
  for (double v : yt.values) {
    const double y = std::round(f.py(v)) + 0.5;
    segment(fl - sz.tick_len, y, fl, y);
  }
  glEnd();

  // colour bar
  double cb_x = pr + sz.pad;
  if (fig.field) {
    const int levels = std::max(1, fig.field->levels);
    for (int k = 0; k < levels; ++k) {
      const double ya = pb - f.H * k / levels, yb = pb - f.H * (k + 1) / levels;
      fill_rect(cb_x, yb, cb_x + cb_bar, ya, colormap(fig.field->map, (k + 0.5) / levels));
    }
    stroke_rect(std::round(cb_x) + 0.5, ft, std::round(cb_x + cb_bar) + 0.5, fb, kInk, 1.0f);
    color(kInk);
    glBegin(GL_LINES);
    for (double v : cb_ticks.values) {
      const double y = std::round(pb - (v - fr.vmin) / (fr.vmax - fr.vmin) * f.H) + 0.5;
      segment(cb_x + cb_bar, y, cb_x + cb_bar + sz.tick_len, y);
    }
    glEnd();
  }

  // legend box (outside the plot, to the right)
  const double lg_x = pr + sz.pad + cb_w + (fig.field ? sz.pad : 0);
  const int row_h = int(std::lround(th_tick * 1.5));
  if (!legend.empty()) {
    const double lg_h = sz.pad + row_h * double(legend.size());
    stroke_rect(std::round(lg_x) + 0.5, ft, std::round(lg_x + legend_w) + 0.5,
                std::round(pt + lg_h) + 0.5, Rgba{190, 190, 190, 255}, 1.0f);
    glEnable(GL_LINE_SMOOTH);
    for (std::size_t k = 0; k < legend.size(); ++k) {
      const auto &e = legend[k];
      const double cy = pt + sz.pad / 2.0 + row_h * (double(k) + 0.5);
      const double sx0 = lg_x + sz.pad / 2.0, sx1 = sx0 + sample_w;
      if (e.kind == LegendEntry::kPatch) {
        fill_rect(sx0, cy - row_h * 0.32, sx1, cy + row_h * 0.32, e.color);
      } else {
        if (e.draw_line) {
          color(e.color);
          glLineWidth(2.0f);
          set_dash(e.dashed);
          glBegin(GL_LINES);
          segment(sx0, cy, sx1, cy);
          glEnd();
          set_dash(false);
        }
        draw_marker(e.marker, 0.5 * (sx0 + sx1), cy, 8, e.color);
      }
    }
  }
  ctx.finish();

  // text, straight into the finished pixels
  PixelView img{ctx.pixels(), W, H};
  if (!fig.title.empty())
    font.draw(img, W / 2.0, sz.pad + font.measure(fig.title, sz.title).ascent, fig.title, sz.title,
              kInk, Align::kCenter);
  const int asc_tick = font.measure("0", sz.tick).ascent;
  for (std::size_t i = 0; i < xt.values.size(); ++i)
    font.draw(img, std::round(f.px(xt.values[i])) + 0.5, fb + sz.tick_len + 3 + asc_tick,
              xt.labels[i], sz.tick, kInk, Align::kCenter);
  for (std::size_t i = 0; i < yt.values.size(); ++i)
    font.draw(img, fl - sz.tick_len - 5, std::round(f.py(yt.values[i])) + asc_tick * 0.4,
              yt.labels[i], sz.tick, kInk, Align::kRight);
  if (!fig.x.label.empty())
    font.draw(img, pl + f.W / 2,
              fb + sz.tick_len + 4 + th_tick + sz.pad / 2.0 +
                  font.measure(fig.x.label, sz.label).ascent,
              fig.x.label, sz.label, kInk, Align::kCenter);
  if (!fig.y.label.empty())
    font.draw_vertical(img, sz.pad + th_label / 2.0, pt + f.H / 2, fig.y.label, sz.label, kInk);
  if (fig.field) {
    for (std::size_t i = 0; i < cb_ticks.values.size(); ++i) {
      const double y = pb - (cb_ticks.values[i] - fr.vmin) / (fr.vmax - fr.vmin) * f.H;
      font.draw(img, cb_x + cb_bar + sz.tick_len + 4, y + asc_tick * 0.4, cb_ticks.labels[i],
                sz.tick, kInk);
    }
    if (!fig.field->colorbar_label.empty())
      font.draw_vertical(img, cb_x + cb_w - sz.pad - th_label / 2.0, pt + f.H / 2,
                         fig.field->colorbar_label, sz.label, kInk);
  }
  for (std::size_t k = 0; k < legend.size(); ++k) {
    const double cy = pt + sz.pad / 2.0 + row_h * (double(k) + 0.5);
    font.draw(img, lg_x + sz.pad + sample_w, cy + asc_tick * 0.4, legend[k].label, sz.legend, kInk);
  }
  for (const auto &a : fig.annotations)
    if (a.x >= f.x0 && a.x <= f.x1 && a.y >= f.y0 && a.y <= f.y1)
      font.draw(img, f.px(a.x) + 6, f.py(a.y) - 6, a.text, sz.tick, kInk);
  if (!fig.footnote.empty())
    font.draw(img, sz.pad, H - sz.pad, fig.footnote, sz.foot, kSubtle);
}

void check_size(const Figure &fig) {
  if (fig.width_px < kMinSize_px || fig.width_px > kMaxSize_px || fig.height_px < kMinSize_px ||
      fig.height_px > kMaxSize_px)
    throw SimError(ErrorKind::kInvalidInput, "",
                   "plot size " + std::to_string(fig.width_px) + "x" +
                       std::to_string(fig.height_px) + " px is outside " +
                       std::to_string(kMinSize_px) + ".." + std::to_string(kMaxSize_px));
}

} // namespace

Image render_image(const Figure &fig) {
  check_size(fig);
  GlContext &ctx = thread_context();
  ctx.bind(fig.width_px, fig.height_px);
  draw_figure(fig, ctx);
  Image img;
  img.width = fig.width_px;
  img.height = fig.height_px;
  img.rgba.assign(ctx.pixels(),
                  ctx.pixels() + std::size_t(img.width) * std::size_t(img.height) * 4);
  return img;
}

std::string render_png(const Figure &fig) {
  check_size(fig);
  GlContext &ctx = thread_context();
  ctx.bind(fig.width_px, fig.height_px);
  draw_figure(fig, ctx);
  return encode_png(ctx.pixels(), fig.width_px, fig.height_px);
}

} // namespace wb::render
