#include "workers/plot_renderer.hpp"

namespace wb::workers {

PlotRenderer::PlotRenderer(int threads) {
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
      cv_.wait(lk, [this] { return stop_ || !tasks_.empty(); });
      if (tasks_.empty())
        return; // stopping and nothing left
      task = std::move(tasks_.front());
      tasks_.pop_front();
    }
    task(); // exceptions go to the future
    std::lock_guard lk(mu_);
    ++rendered_;
  }
}

std::string PlotRenderer::png(render::Figure fig) {
  std::packaged_task<std::string()> task([f = std::move(fig)]() { return report::png(f); });
  auto result = task.get_future();
  {
    std::lock_guard lk(mu_);
    tasks_.push_back(std::move(task));
  }
  cv_.notify_one();
  return result.get();
}

std::size_t PlotRenderer::rendered() const {
  std::lock_guard lk(mu_);
  return rendered_;
}

std::vector<PlotArtifact> standard_plots(PlotRenderer &renderer, const std::string &result_json,
                                         const std::string &footnote) {
  const Json doc = Json::parse(result_json);
  std::vector<PlotArtifact> out;
  report::PlotOptions opt;
  opt.footnote = footnote;
  for (const auto &info : report::run_plot_catalog(doc))
    out.push_back({"plot_" + info.name + ".png", info.title,
                   renderer.png(report::run_figure(doc, info.name, opt))});
  return out;
}

} // namespace wb::workers
