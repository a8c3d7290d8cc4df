// The service's plot renderer (server/workers/plot_renderer.hpp): PNGs from rendering
// threads, a run's plots ahead of requested ones, a bounded request queue, errors carried
// back to the caller, and the standard plots of a real result.
#include "workers/plot_renderer.hpp"

#include "render/plots.hpp"

#include "study/result_io.hpp"
#include "study/run.hpp"
#include "support/common.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <mutex>
#include <thread>

namespace {

using wb::workers::PlotRenderer;
using Priority = PlotRenderer::Priority;

// a line plot whose cost grows with its size and point count
wb::render::Figure figure(int w, int h, int points = 200) {
  wb::render::CyclePlot p;
  p.title = "renderer test";
  p.quantity = "force";
  p.unit = "N";
  p.width_px = w;
  p.height_px = h;
  wb::render::Curve c;
  c.label = "a";
  for (int i = 0; i < points; ++i) {
    p.t_over_T.push_back(double(i) / points);
    c.y.push_back(std::sin(0.01 * i));
  }
  p.curves = {c};
  return wb::render::cycle_plot(p);
}

using wbtest::is_png;

void wait_until(const std::function<bool()> &cond) {
  for (int i = 0; i < 20000 && !cond(); ++i)
    std::this_thread::sleep_for(std::chrono::microseconds(100));
}

TEST(PlotRenderer, RendersOnItsThreadsAndCounts) {
  PlotRenderer r(2);
  std::vector<std::thread> ts;
  std::atomic<int> ok{0};
  for (int i = 0; i < 6; ++i)
    ts.emplace_back([&] { ok += is_png(r.png(figure(300, 200))) ? 1 : 0; });
  for (auto &t : ts)
    t.join();
  EXPECT_EQ(ok.load(), 6);
  EXPECT_EQ(r.rendered(), 6u);
  EXPECT_EQ(r.waiting(), 0u);
  // the same figure, the same bytes, whichever thread drew it
  EXPECT_EQ(r.png(figure(300, 200)), r.png(figure(300, 200)));
}

TEST(PlotRenderer, ARunsPlotsGoAheadOfRequestsAndTheRequestQueueIsBounded) {
  PlotRenderer r(1, 3);
  std::mutex mu;
  std::vector<std::string> order; // the order in which the rendering thread took the jobs
  auto job = [&](std::string name, Priority p) {
    return std::thread([&r, &mu, &order, name, p] {
      try {
        r.run(
            [&mu, &order, name] {
              {
                std::lock_guard lk(mu);
                order.push_back(name);
              }
              return wb::report::png(figure(400, 260));
            },
            p);
      } catch (const wb::workers::RendererBusy &) {
        std::lock_guard lk(mu);
        order.push_back(name + ":busy");
      }
    });
  };
  // a job holds the only thread until released...
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::thread blocker([&] {
    r.run(
        [&mu, &order, released] {
          {
            std::lock_guard lk(mu);
            order.push_back("blocker");
          }
          released.wait();
          return std::string("held");
        },
        Priority::kRequest);
  });
  wait_until([&] { return r.rendering() == 1; });
  ASSERT_EQ(r.rendering(), 1u);
  // ...while three requests fill the request queue, a fourth is refused, and a run's plot
  // queued after them is drawn before them
  std::vector<std::thread> reqs;
  for (int i = 0; i < 3; ++i) {
    reqs.push_back(job("request" + std::to_string(i), Priority::kRequest));
    wait_until([&, i] { return r.waiting() == std::size_t(i + 1); });
  }
  std::thread refused = job("request3", Priority::kRequest);
  refused.join();
  std::thread run = job("run", Priority::kRun);
  wait_until([&] { return r.waiting() == 4; });
  ASSERT_EQ(r.waiting(), 4u);
  release.set_value();
  blocker.join();
  run.join();
  for (auto &t : reqs)
    t.join();
  ASSERT_EQ(order.size(), 6u);
  EXPECT_EQ(order[0], "blocker");
  EXPECT_EQ(order[1], "request3:busy");
  EXPECT_EQ(order[2], "run") << "the run's plot waited behind requests";
  EXPECT_EQ(order[3], "request0"); // then the requests, first come first served
  EXPECT_EQ(order[5], "request2");
  EXPECT_EQ(r.refused(), 1u);
}

TEST(PlotRenderer, RenderErrorsReachTheCaller) {
  PlotRenderer r(1);
  try {
    r.png(figure(10, 10));
    FAIL() << "a 10x10 plot was rendered";
  } catch (const wb::SimError &e) {
    EXPECT_EQ(e.kind(), wb::ErrorKind::kInvalidInput);
  }
  EXPECT_TRUE(is_png(r.png(figure(300, 200)))); // and the thread is still there
}

TEST(PlotRenderer, StandardPlotsOfARealResultAndTheStopFlag) {
  const wb::RunConfig cfg =
      wb::load_config(wb::Json{{"preset", "blowfly-lehmann"},
                               {"simulation", {{"blades", 5}, {"steps_per_cycle", 80}}}},
                      ".", {});
  const std::string doc = wb::result_document(cfg, wb::run_quasi_steady(cfg)).dump();
  PlotRenderer r(1);
  const auto all = wb::workers::standard_plots(r, doc, "run 1");
  ASSERT_EQ(all.size(), 4u);
  for (const auto &p : all) {
    EXPECT_EQ(p.name.rfind("plot_", 0), 0u);
    EXPECT_TRUE(is_png(p.bytes)) << p.name;
  }
  int calls = 0;
  const auto some = wb::workers::standard_plots(r, doc, "run 1", [&] { return ++calls > 2; });
  EXPECT_EQ(some.size(), 2u); // stopped before the third
}

} // namespace
