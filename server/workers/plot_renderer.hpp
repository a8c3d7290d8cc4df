#pragma once
// Plot rendering for the service: a few threads, each with its own off-screen OpenGL context
// and font (engine/render), take figures from a queue and return PNG bytes. Workers and
// HTTP handlers hand their figures here, so the number of GL contexts is fixed and plotting
// cannot take more cores than configured, however many requests arrive.
#include "report/run_plots.hpp"

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace wb::workers {

class PlotRenderer {
public:
  explicit PlotRenderer(int threads = 1);
  ~PlotRenderer();
  PlotRenderer(const PlotRenderer &) = delete;
  PlotRenderer &operator=(const PlotRenderer &) = delete;

  // renders on a rendering thread and waits; rethrows the renderer's SimError
  std::string png(render::Figure fig);
  std::size_t rendered() const;

private:
  void loop();
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::packaged_task<std::string()>> tasks_;
  std::vector<std::thread> threads_;
  bool stop_ = false;
  std::size_t rendered_ = 0;
};

struct PlotArtifact {
  std::string name, title, bytes; // name: plot_<kind>.png
};

// the standard plots of a result document (report::run_plot_catalog), rendered at the
// default size; footnote names the run. Throws what parsing or rendering throws.
std::vector<PlotArtifact> standard_plots(PlotRenderer &renderer, const std::string &result_json,
                                         const std::string &footnote);

} // namespace wb::workers
