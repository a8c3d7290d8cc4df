#pragma once
// Which plots fit a result document, and how a result document (schemas/result.schema.json)
// or a sweep table becomes a Figure. The service renders these as run artifacts and on
// request; `wingbeat render` renders them from a file. Errors are SimError(kInvalidInput)
// with a pointer into the options ("/quantities/1") or the document ("/time_series").
#include "render/figure.hpp"
#include "study/spec.hpp"

#include <string>
#include <vector>

namespace wb::report {

struct PlotOptions {
  int width_px = 1200, height_px = 800;
  int cycles = 1;                      // repetitions of the stored (periodic) last cycle, 1..20
  std::vector<std::string> quantities; // time-series columns; empty: the plot's default set
  std::string footnote;                // e.g. "run 12 · blowfly-lehmann"
};

struct PlotInfo {
  std::string name;                    // "kinematics": artifact plot_kinematics.png
  std::string title;                   // "Wing kinematics"
  std::vector<std::string> quantities; // default columns
};

// the plots this result supports: for a quasi-steady result its time-series plots (none
// without a time series); for a flight or control result (an `analysis` member with `kind`)
// eigenvalues, pole_loci, stability_map, delay_map, response..., passive_... as its analysis
// has them (docs/API.md "Flight and control results"), never the quasi-steady ones
std::vector<PlotInfo> run_plot_catalog(const Json &result);
// the time-series columns with their units, for choosing quantities
std::vector<std::pair<std::string, std::string>> time_series_columns(const Json &result);

// name: one of the catalog's names; throws SimError(kInvalidInput) for an unknown name,
// unknown quantities, quantities with different units, or options out of range
render::Figure run_figure(const Json &result, const std::string &name, const PlotOptions &opt);

// checks sizes and cycles (pointer "/width", "/height", "/cycles")
void check_options(const PlotOptions &opt);

struct SweepPlotOptions {
  std::string y;      // summary key (default: the members' headline value, e.g.
                      // closed_loop_max_real_per_s, else vertical_force_mean_N when present)
  std::string x;      // swept path (default: the first parameter)
  std::string series; // swept path, one line per value (default: the second parameter)
  bool map = false;   // heat map of y over (x, series) instead of lines
  int width_px = 1200, height_px = 800;
  std::string footnote;
};

// sweep: the sweep resource (parameters: [{path, values}]); table: the /table document
// (columns, rows). Members without a value of y are left out (failed or not finished).
render::Figure sweep_figure(const Json &sweep, const Json &table, const SweepPlotOptions &opt);

// call from main() before starting threads (render::prefer_single_thread_rasterizer)
void prepare_rendering();

// PNG bytes of a figure (render/renderer.hpp: this thread's off-screen context)
std::string png(const render::Figure &fig);

// "vertical_force_mean_N" -> {"vertical force mean", "N"}; "_W_per_kg_body" -> "W/kg body"
std::pair<std::string, std::string> split_unit(const std::string &key);

} // namespace wb::report
