#include "workers/plot_renderer.hpp"

namespace wb::workers {

PlotRenderer::PlotRenderer(int threads, int max_waiting_requests)
    : max_waiting_requests_(std::size_t(std::max(1, max_waiting_requests))) {
  for (int i = 0; i < std::max(1, threads); ++i)
    threads_.emplace_back([this] { loop(); });
}

PlotRenderer::~PlotRenderer() {
  {
    std::lock_guard lk(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  for (auto &t : threads_)
    t.join();
}

void PlotRenderer::loop() {
  while (true) {
    std::packaged_task<std::string()> task;
    {
      std::unique_lock lk(mu_);
      cv_.wait(lk, [this] { return stop_ || !runs_.empty() || !requests_.empty(); });
      auto &q = !runs_.empty() ? runs_ : requests_; // a run's plots first
      if (q.empty())
        return; // stopping and nothing left
      task = std::move(q.front());
      q.pop_front();
      ++rendering_;
    }
    task(); // exceptions go to the future
    std::lock_guard lk(mu_);
    --rendering_;
  }
}

std::string PlotRenderer::png(render::Figure fig, Priority priority) {
  // counted before the future is ready, so a caller that has its PNG sees it counted
  return run(
      [this, f = std::move(fig)]() {
        std::string bytes = report::png(f);
        rendered_.fetch_add(1);
        return bytes;
      },
      priority);
}

std::string PlotRenderer::run(std::function<std::string()> job, Priority priority) {
  std::packaged_task<std::string()> task(std::move(job));
  auto result = task.get_future();
  {
    std::lock_guard lk(mu_);
    if (priority == Priority::kRequest) {
      if (requests_.size() >= max_waiting_requests_) {
        ++refused_;
        throw RendererBusy();
      }
      requests_.push_back(std::move(task));
    } else {
      runs_.push_back(std::move(task));
    }
  }
  cv_.notify_one();
  return result.get();
}

std::size_t PlotRenderer::rendered() const { return rendered_.load(); }

std::size_t PlotRenderer::rendering() const {
  std::lock_guard lk(mu_);
  return rendering_;
}

std::size_t PlotRenderer::waiting() const {
  std::lock_guard lk(mu_);
  return runs_.size() + requests_.size();
}

std::size_t PlotRenderer::refused() const {
  std::lock_guard lk(mu_);
  return refused_;
}

std::vector<PlotArtifact> standard_plots(PlotRenderer &renderer, const std::string &result_json,
                                         const std::string &footnote,
                                         const std::function<bool()> &stop) {
  const Json doc = Json::parse(result_json);
  std::vector<PlotArtifact> out;
  report::PlotOptions opt;
  opt.footnote = footnote;
  for (const auto &info : report::run_plot_catalog(doc)) {
    if (stop && stop())
      break;
    // a plot whose data does not fit (SimError) is left out; the others are still stored, and
    // the left-out one answers its error on request (GET .../plots/{name}.png)
    try {
      out.push_back({"plot_" + info.name + ".png", info.title,
                     renderer.png(report::run_figure(doc, info.name, opt))});
    } catch (const SimError &) {
      continue;
    }
  }
  return out;
}

} // namespace wb::workers
