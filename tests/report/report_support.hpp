#pragma once
// Helpers shared by the tests of engine/report (run_plots_test.cpp, flight_plots_test.cpp,
// cfd_plots_test.cpp, flexible_wing_plots_test.cpp).
#include "core/error.hpp"
#include "report/run_plots.hpp"

#include <gtest/gtest.h>
#include <string>
#include <vector>

namespace wb::report::test_support {

inline bool ends_with(const std::string &s, const std::string &end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

// small figures keep the rendering tests quick
inline PlotOptions small_plot() {
  PlotOptions o;
  o.width_px = 400;
  o.height_px = 260;
  return o;
}

// the pointer of the first problem of the SimError(kInvalidInput) that f throws
template <class F> std::string error_pointer(F &&f) {
  try {
    f();
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidInput) << e.what();
    return e.problems().empty() ? "(no problem)" : e.problems().front().pointer;
  }
  return "(no exception)";
}

// the names of the plots a result document offers, in catalogue order
inline std::vector<std::string> plot_names(const Json &doc) {
  std::vector<std::string> out;
  for (const auto &p : run_plot_catalog(doc))
    out.push_back(p.name);
  return out;
}

} // namespace wb::report::test_support
