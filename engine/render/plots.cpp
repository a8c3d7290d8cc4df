#include "render/plots.hpp"

#include "render/ticks.hpp"

#include <algorithm>
#include <cmath>

namespace wb::render {

namespace {

constexpr Marker kMarkers[] = {Marker::kCircle, Marker::kSquare, Marker::kTriangle,
                               Marker::kDiamond, Marker::kCross};

std::string axis_label(const std::string &quantity, const std::string &unit) {
  return unit.empty() ? quantity : quantity + " (" + unit + ")";
}

double max_abs(const std::vector<double> &v) {
  double m = 0;
  for (double x : v)
    if (std::isfinite(x))
      m = std::max(m, std::abs(x));
  return m;
}

// size, title and footnote, which every plot kind has
template <class Plot> Figure base_figure(const Plot &p) {
  Figure fig;
  fig.width_px = p.width_px;
  fig.height_px = p.height_px;
  fig.title = p.title;
  fig.footnote = p.footnote;
  return fig;
}

} // namespace

Figure cycle_plot(const CyclePlot &p) {
  Figure fig = base_figure(p);
  double m = 0;
  for (const auto &c : p.curves)
    m = std::max(m, max_abs(c.y));
  const ScaledUnit su = si_prefixed(p.unit, m);
  fig.y.label = axis_label(p.quantity, su.unit);
  fig.x.label = "time (t/T)";
  const std::size_t n = p.t_over_T.size();
  const int cycles = p.periodic ? std::max(1, p.cycles) : 1;
  fig.x.min = 0;
  fig.x.max = cycles;
  fig.zero_lines = p.zero_line;
  if (!p.periodic && n > 0) {
    fig.x.min = p.t_over_T.front();
    fig.x.max = p.t_over_T.back();
    for (const auto &[a, b] : p.marks)
      fig.bands.push_back({a, b});
    if (!p.marks.empty())
      fig.band_label = p.mark_label;
  } else {
    for (int c = 0; c < cycles; ++c)
      for (const auto &[a, b] : p.downstroke)
        fig.bands.push_back({c + a, c + b});
    if (!p.downstroke.empty())
      fig.band_label = "downstroke";
  }
  for (std::size_t k = 0; k < p.curves.size(); ++k) {
    const Curve &cv = p.curves[k];
    Line ln;
    ln.label = cv.label;
    ln.color = series_color(k);
    ln.dashed = cv.dashed;
    ln.shade_negative = cv.shade_negative;
    ln.negative_label = cv.negative_label;
    const std::size_t rows = std::min(n, cv.y.size());
    ln.x.reserve(rows * std::size_t(cycles) + 1);
    ln.y.reserve(rows * std::size_t(cycles) + 1);
    for (int c = 0; c < cycles; ++c)
      for (std::size_t i = 0; i < rows; ++i) {
        ln.x.push_back(c + p.t_over_T[i]);
        ln.y.push_back(cv.y[i] * su.factor);
      }
    if (rows > 0 && p.periodic) { // close the last cycle at t/T = cycles (periodic)
      ln.x.push_back(cycles + p.t_over_T[0]);
      ln.y.push_back(cv.y[0] * su.factor);
    }
    fig.lines.push_back(std::move(ln));
  }
  return fig;
}

Figure sweep_plot(const SweepPlot &p) {
  Figure fig = base_figure(p);
  double m = 0;
  for (const auto &g : p.groups)
    m = std::max(m, max_abs(g.y));
  const ScaledUnit su = si_prefixed(p.unit, m);
  fig.y.label = axis_label(p.quantity, su.unit);
  fig.x.label = p.x_label;
  fig.x.integer_ticks = p.integer_x;
  for (std::size_t k = 0; k < p.groups.size(); ++k) {
    const SweepGroup &g = p.groups[k];
    Line ln;
    ln.label = g.label;
    ln.color = series_color(k);
    ln.marker = kMarkers[k % std::size(kMarkers)];
    ln.marker_px = 9;
    // sort by x so that the line reads left to right
    std::vector<std::size_t> order(std::min(g.x.size(), g.y.size()));
    for (std::size_t i = 0; i < order.size(); ++i)
      order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return g.x[a] < g.x[b]; });
    for (std::size_t i : order) {
      ln.x.push_back(g.x[i]);
      ln.y.push_back(g.y[i] * su.factor);
    }
    fig.lines.push_back(std::move(ln));
  }
  return fig;
}

Figure eigen_plot(const EigenPlot &p) {
  Figure fig = base_figure(p);
  fig.x.label = "Re(\xCE\xBB) (" + p.unit + ")";
  fig.y.label = "Im(\xCE\xBB) (" + p.unit + ")";
  fig.zero_lines = true;
  const double inf = std::numeric_limits<double>::infinity();
  fig.regions.push_back({-inf, 0, -inf, inf, Rgba{0, 158, 115, 28}});
  fig.region_label = "stable (Re \xCE\xBB < 0)";
  for (std::size_t k = 0; k < p.loci.size(); ++k) {
    Line ln;
    ln.label = p.loci[k].first;
    ln.color = series_color(k + 1);
    ln.marker = Marker::kCircle;
    ln.marker_px = 4;
    ln.width_px = 1.5f;
    for (const auto &z : p.loci[k].second) {
      ln.x.push_back(z.real());
      ln.y.push_back(z.imag());
    }
    fig.lines.push_back(std::move(ln));
  }
  Line pts;
  pts.label = "eigenvalues";
  pts.color = series_color(0);
  pts.draw_line = false;
  pts.marker = Marker::kCross;
  pts.marker_px = 14;
  for (std::size_t i = 0; i < p.values.size(); ++i) {
    pts.x.push_back(p.values[i].real());
    pts.y.push_back(p.values[i].imag());
    if (i < p.labels.size() && !p.labels[i].empty())
      fig.annotations.push_back({p.values[i].real(), p.values[i].imag(), p.labels[i]});
  }
  fig.lines.push_back(std::move(pts));
  return fig;
}

Figure map_plot(const MapPlot &p) {
  Figure fig = base_figure(p);
  fig.x.label = p.x_label;
  fig.y.label = p.y_label;
  fig.equal_aspect = p.equal_aspect;
  fig.field = p.field;
  // a diverging map gets an odd number of classes, so that values near zero fall in the
  // middle, near-white class instead of light red or light blue
  if (fig.field->map == Colormap::kDiverging && fig.field->levels % 2 == 0)
    fig.field->levels += 1;
  fig.x.min = p.field.x0;
  fig.x.max = p.field.x1;
  fig.y.min = p.field.y0;
  fig.y.max = p.field.y1;
  if (p.equal_aspect) { // let the renderer widen one axis
    fig.x.min.reset();
    fig.x.max.reset();
    fig.y.min.reset();
    fig.y.max.reset();
  }
  return fig;
}

Figure stroke_plot(const StrokePlot &p) {
  Figure fig = base_figure(p);
  fig.x.label = "position along the stroke plane (" + p.length_unit + ")";
  fig.y.label = "deviation from the stroke plane (" + p.length_unit + ")";
  fig.equal_aspect = true;
  Line tip;
  tip.label = "wing tip path";
  tip.color = Rgba{120, 120, 120, 255};
  tip.width_px = 1.5f;
  tip.dashed = true;
  tip.x = p.tip_x;
  tip.y = p.tip_y;
  if (!tip.x.empty()) { // closed path
    tip.x.push_back(tip.x.front());
    tip.y.push_back(tip.y.front());
  }
  fig.lines.push_back(std::move(tip));
  Segments down, up;
  down.color = series_color(0);
  down.label = "chord, downstroke (dot: leading edge)";
  up.color = series_color(1);
  up.label = "chord, upstroke" + p.upstroke_note;
  for (std::size_t i = 0; i < p.le_x.size(); ++i) {
    Segments &s = i < p.chord_downstroke.size() && p.chord_downstroke[i] ? down : up;
    s.x0.push_back(p.le_x[i]);
    s.y0.push_back(p.le_y[i]);
    s.x1.push_back(p.te_x[i]);
    s.y1.push_back(p.te_y[i]);
  }
  fig.segments.push_back(std::move(down));
  fig.segments.push_back(std::move(up));
  return fig;
}

} // namespace wb::render
