#pragma once
// Plot rendering for the service: a few threads, each with its own off-screen OpenGL context
// and font (engine/render), take figures from two queues and return PNG bytes. Workers'
// plots (a run waits for them) go first; plots requested over HTTP queue behind them, and
// at most `max_waiting_requests` wait, so a flood of requests can neither delay runs nor
// hold every HTTP thread: the excess is refused (RendererBusy, answered 503 Retry-After).
#include "report/run_plots.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace wb::workers {

struct RendererBusy : std::runtime_error {
  RendererBusy() : std::runtime_error("the plot renderer's request queue is full") {}
};

class PlotRenderer {
public:
  enum class Priority { kRun, kRequest };
  explicit PlotRenderer(int threads = 1, int max_waiting_requests = 8);
  ~PlotRenderer();
  PlotRenderer(const PlotRenderer &) = delete;
  PlotRenderer &operator=(const PlotRenderer &) = delete;

  // renders on a rendering thread and waits; rethrows the renderer's SimError; a kRequest
  // beyond the waiting limit throws RendererBusy at once
  std::string png(render::Figure fig, Priority priority = Priority::kRun);
  // any job on a rendering thread (the thread's GL context is current there), in the same
  // queues; png() is this with report::png. Tests use it to hold a thread deterministically.
  std::string run(std::function<std::string()> job, Priority priority);
  std::size_t rendered() const;
  std::size_t refused() const;
  std::size_t waiting() const;   // tasks queued, not yet taken by a rendering thread
  std::size_t rendering() const; // tasks being drawn now

private:
  void loop();
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::packaged_task<std::string()>> runs_, requests_;
  std::vector<std::thread> threads_;
  std::size_t max_waiting_requests_;
  bool stop_ = false;
  std::atomic<std::size_t> rendered_{0}; // successful renders
  std::size_t refused_ = 0, rendering_ = 0;
};

struct PlotArtifact {
  std::string name, title, bytes; // name: plot_<kind>.png
};

// the standard plots of a result document (report::run_plot_catalog), rendered at the
// default size; footnote names the run. `stop` is checked before each plot: once it is set
// the plots rendered so far are returned. Throws what parsing or rendering throws.
std::vector<PlotArtifact> standard_plots(PlotRenderer &renderer, const std::string &result_json,
                                         const std::string &footnote,
                                         const std::function<bool()> &stop = {});

} // namespace wb::workers
