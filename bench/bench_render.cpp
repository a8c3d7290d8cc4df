// Plot rendering (engine/render, docs/PERFORMANCE.md "Plots"): a 1200x800 line plot of
// 10,000 points (the target: 20 per second on one core), split into drawing and PNG
// encoding, the four standard plots of a blowfly run, and a 256x256 field map with arrows.
// Run with LP_NUM_THREADS=0 for llvmpipe's single-threaded rasterizer (one core).
#include "render/plots.hpp"
#include "render/png.hpp"
#include "render/renderer.hpp"
#include "report/run_plots.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"

#include <benchmark/benchmark.h>
#include <cmath>

namespace {

using namespace wb::render;

Figure line_plot(int points) {
  CyclePlot p;
  p.title = "Benchmark: 10,000-point time series";
  p.quantity = "force";
  p.unit = "N";
  p.downstroke = {{0, 0.5}};
  Curve a{"signal", {}, false, true, "negative"}, b{"second", {}, true, false, ""};
  for (int i = 0; i < points; ++i) {
    const double t = double(i) / points;
    p.t_over_T.push_back(t);
    a.y.push_back(1e-3 * std::sin(2 * M_PI * 5 * t) + 2e-4 * std::sin(2 * M_PI * 37 * t));
    b.y.push_back(5e-4 * std::cos(2 * M_PI * 3 * t));
  }
  p.curves = {a, b};
  return cycle_plot(p);
}

void BM_LinePlot10kPng(benchmark::State &state) {
  const Figure fig = line_plot(10000);
  std::size_t bytes = render_png(fig).size(); // warm-up: llvmpipe compiles its shaders once
  for (auto _ : state)
    bytes = render_png(fig).size();
  state.counters["plots_per_s"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["png_bytes"] = double(bytes);
}
BENCHMARK(BM_LinePlot10kPng)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LinePlot10kDrawOnly(benchmark::State &state) {
  const Figure fig = line_plot(10000);
  render_image(fig); // warm-up
  for (auto _ : state)
    benchmark::DoNotOptimize(render_image(fig).rgba.data());
}
BENCHMARK(BM_LinePlot10kDrawOnly)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PngEncode1200x800(benchmark::State &state) {
  const Image img = render_image(line_plot(10000));
  for (auto _ : state)
    benchmark::DoNotOptimize(encode_png(img.rgba.data(), img.width, img.height).size());
}
BENCHMARK(BM_PngEncode1200x800)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_StandardRunPlots(benchmark::State &state) {
  const wb::RunConfig cfg = wb::load_config(wb::Json{{"preset", "blowfly-lehmann"}}, ".", {});
  const wb::Json doc = wb::result_document(cfg, wb::run_quasi_steady(cfg));
  const auto catalog = wb::report::run_plot_catalog(doc);
  for (auto _ : state)
    for (const auto &p : catalog)
      benchmark::DoNotOptimize(
          wb::report::png(wb::report::run_figure(doc, p.name, wb::report::PlotOptions{})).size());
  state.counters["plots"] = double(catalog.size());
}
BENCHMARK(BM_StandardRunPlots)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FieldMap256(benchmark::State &state) {
  MapPlot m;
  m.title = "Benchmark: 256 x 256 vorticity field";
  m.x_label = "x (mm)";
  m.y_label = "y (mm)";
  m.equal_aspect = true;
  Field &f = m.field;
  f.nx = f.ny = 256;
  f.x0 = f.y0 = -2;
  f.x1 = f.y1 = 2;
  f.map = Colormap::kDiverging;
  f.levels = 16;
  f.colorbar_label = "vorticity (1/s)";
  f.arrow_stride = 16;
  for (int j = 0; j < f.ny; ++j)
    for (int i = 0; i < f.nx; ++i) {
      const double x = -2 + 4.0 * i / 255, y = -2 + 4.0 * j / 255;
      f.values.push_back(std::exp(-((x - 0.7) * (x - 0.7) + y * y)) -
                         std::exp(-((x + 0.7) * (x + 0.7) + y * y)));
      f.mask.push_back(x * x / 0.16 + y * y / 0.01 < 1);
      f.u.push_back(-y);
      f.v.push_back(x);
    }
  const Figure fig = map_plot(m);
  render_png(fig); // warm-up
  for (auto _ : state)
    benchmark::DoNotOptimize(render_png(fig).size());
}
BENCHMARK(BM_FieldMap256)->Unit(benchmark::kMillisecond)->UseRealTime();

} // namespace

BENCHMARK_MAIN();
