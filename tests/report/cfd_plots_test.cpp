// The plots of CFD results (report/run_plots.hpp, docs/API.md "CFD runs"): a short run of the
// coarse cylinder preset, its catalog (force coefficients, vorticity), the figures' data with
// the bodies' mask, PNGs of the requested size, and options or documents that do not fit.
#include "report/report_support.hpp"
#include "report/run_plots.hpp"

#include "render/png.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "support/common.hpp"

#include <algorithm>
#include <gtest/gtest.h>

namespace wb::report::cfd_plots_test {
namespace {

using test_support::error_pointer;
using test_support::plot_names;
using test_support::small_plot;

// the result document of a 3 s run of the coarse cylinder, computed once
const Json &cylinder() {
  static const Json doc = [] {
    const RunConfig cfg = load_config({{"preset", "cylinder-re100-coarse"},
                                       {"cfd", {{"duration_s", 3}, {"output_times_s", {3}}}}},
                                      "");
    const RunResult r = run_spec(cfg);
    EXPECT_EQ(r.status, RunStatus::kSucceeded) << r.error;
    return result_document(cfg, r);
  }();
  return doc;
}

TEST(CfdPlots, CatalogHasForceCoefficientsAndVorticityOnly) {
  const auto n = plot_names(cylinder());
  EXPECT_EQ(n, (std::vector<std::string>{"force_coefficients", "vorticity"}));
  const auto cat = run_plot_catalog(cylinder());
  EXPECT_EQ(cat[0].quantities, (std::vector<std::string>{"drag_coefficient", "lift_coefficient"}));
}

TEST(CfdPlots, ForceCoefficientsOverConvectiveTime) {
  const render::Figure f = run_figure(cylinder(), "force_coefficients", small_plot());
  ASSERT_EQ(f.lines.size(), 2u);
  EXPECT_EQ(f.lines[0].label, "drag C_D");
  EXPECT_EQ(f.lines[1].label, "lift C_L");
  EXPECT_NE(f.x.label.find("t U/L"), std::string::npos) << f.x.label;
  EXPECT_EQ(f.y.label, "force coefficient");
  // U = L = 1: t U / L = t; the run ends at the first step end at or after 3 s
  EXPECT_GE(f.lines[0].x.back(), 3 - 1e-9);
  EXPECT_LT(f.lines[0].x.back(), 3.05);
  EXPECT_GT(f.lines[0].y.back(), 0);
  EXPECT_NE(f.footnote.find("Re 100"), std::string::npos) << f.footnote;
  const std::string png_bytes = png(f);
  EXPECT_TRUE(wbtest::is_png(png_bytes));
  const render::DecodedPng d = render::decode_png(png_bytes);
  EXPECT_EQ(d.width, 400);
  EXPECT_EQ(d.height, 260);
  // another quantity of the same unit, and a pointer for one that does not exist
  PlotOptions o = small_plot();
  o.quantities = {"pressure_drag_coefficient", "drag_coefficient"};
  EXPECT_EQ(run_figure(cylinder(), "force_coefficients", o).lines.size(), 2u);
  o.quantities = {"drag_coefficient", "power_W_per_m"};
  EXPECT_EQ(error_pointer([&] { run_figure(cylinder(), "force_coefficients", o); }),
            "/quantities/1");
  o.quantities = {"nope"};
  EXPECT_EQ(error_pointer([&] { run_figure(cylinder(), "force_coefficients", o); }),
            "/quantities/0");
  o = small_plot();
  o.cycles = 2;
  EXPECT_EQ(error_pointer([&] { run_figure(cylinder(), "force_coefficients", o); }), "/cycles");
}

TEST(CfdPlots, VorticityShowsTheBody) {
  const render::Figure f = run_figure(cylinder(), "vorticity", small_plot());
  ASSERT_TRUE(f.field.has_value());
  const render::Field &fd = *f.field;
  EXPECT_EQ(fd.nx, 128);
  EXPECT_EQ(fd.ny, 96);
  EXPECT_EQ(fd.map, render::Colormap::kDiverging);
  ASSERT_EQ(fd.mask.size(), fd.values.size());
  EXPECT_GT(std::count(fd.mask.begin(), fd.mask.end(), 1), 25);
  ASSERT_TRUE(fd.vmax.has_value());
  EXPECT_GT(*fd.vmax, 0);
  EXPECT_NEAR(*fd.vmin, -*fd.vmax, 1e-12);
  EXPECT_TRUE(f.equal_aspect);
  EXPECT_NE(f.title.find("Vorticity at t = 3"), std::string::npos) << f.title;
  EXPECT_NE(fd.colorbar_label.find("1/s"), std::string::npos);
  const std::string bytes = png(f);
  EXPECT_TRUE(wbtest::is_png(bytes));
  PlotOptions o = small_plot();
  o.quantities = {"drag_coefficient"};
  EXPECT_EQ(error_pointer([&] { run_figure(cylinder(), "vorticity", o); }), "/quantities");
}

TEST(CfdPlots, DocumentsWithoutTheirDataSayWhere) {
  Json doc = cylinder();
  doc["analysis"].erase("vorticity_snapshot");
  EXPECT_EQ(plot_names(doc), (std::vector<std::string>{"force_coefficients"}));
  EXPECT_EQ(error_pointer([&] { run_figure(doc, "vorticity", small_plot()); }),
            "/analysis/vorticity_snapshot");
  doc = cylinder();
  doc["analysis"]["vorticity_snapshot"]["values_1_s"] = Json::array({1, 2, 3});
  EXPECT_EQ(error_pointer([&] { run_figure(doc, "vorticity", small_plot()); }),
            "/analysis/vorticity_snapshot");
  // the quasi-steady plots are not CFD plots
  EXPECT_EQ(error_pointer([&] { run_figure(cylinder(), "forces", small_plot()); }), "/name");
}

} // namespace
} // namespace wb::report::cfd_plots_test
