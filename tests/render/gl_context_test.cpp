// The off-screen OpenGL context (render/gl_context.hpp): one per thread, sized buffers.
#include "render/gl_context.hpp"

#include "core/error.hpp"

#include <GL/gl.h>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <thread>

namespace wb::render {
namespace {

void expect_invalid_size(int w, int h) {
  try {
    thread_context().bind(w, h);
    ADD_FAILURE() << w << "x" << h << ": no exception";
  } catch (const SimError &e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidInput) << w << "x" << h;
    EXPECT_NE(std::string(e.what()).find(std::to_string(w) + "x" + std::to_string(h)),
              std::string::npos)
        << e.what();
  }
}

TEST(GlContext, OnePerThreadReused) {
  GlContext *here = &thread_context();
  EXPECT_EQ(here, &thread_context());
  GlContext *there = nullptr, *there_again = nullptr;
  std::thread([&] {
    there = &thread_context();
    there_again = &thread_context();
  }).join();
  EXPECT_EQ(there, there_again);
  EXPECT_NE(there, here);
}

TEST(GlContext, BindSetsTheSize) {
  GlContext &ctx = thread_context();
  ctx.bind(64, 32);
  EXPECT_EQ(ctx.width(), 64);
  EXPECT_EQ(ctx.height(), 32);
  EXPECT_NE(ctx.pixels(), nullptr);
  ctx.finish();
  ctx.bind(20, 90); // smaller area, different shape
  EXPECT_EQ(ctx.width(), 20);
  EXPECT_EQ(ctx.height(), 90);
  ctx.bind(300, 200); // grows
  EXPECT_EQ(ctx.width(), 300);
  ctx.pixels()[300 * 200 * 4 - 1] = 7; // the whole buffer is there
  ctx.finish();
}

TEST(GlContext, SizesOutsideTheLimitAreInvalidInput) {
  EXPECT_EQ(GlContext::max_size(), 16384);
  expect_invalid_size(0, 10);
  expect_invalid_size(10, 0);
  expect_invalid_size(-1, 10);
  expect_invalid_size(GlContext::max_size() + 1, 1);
  expect_invalid_size(1, GlContext::max_size() + 1);
  // still usable
  thread_context().bind(8, 8);
  EXPECT_EQ(thread_context().width(), 8);
}

TEST(GlContext, IndependentContexts) {
  GlContext a, b;
  a.bind(16, 16);
  b.bind(32, 8);
  EXPECT_EQ(a.width(), 16);
  EXPECT_EQ(b.width(), 32);
  EXPECT_NE(a.pixels(), b.pixels());
}

} // namespace
} // namespace wb::render

namespace {
[[maybe_unused]] long resident_kib() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0)
      return std::stol(line.substr(6));
  return -1;
}
} // namespace

// Mesa 22's OSMesa keeps a colour buffer for every size a context was made current with;
// without a new context per size, 12 distinct 1500 x 1500 plots held about 110 MB more
// (docs/SERVER.md "Plots"). Memory, not time: the bound is the size of a few buffers.
TEST(GlContext, DistinctSizesDoNotAccumulateBuffers) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's quarantine keeps freed buffers resident";
#else
  wb::render::GlContext ctx;
  ctx.bind(1500, 1500);
  ctx.finish();
  const long before = resident_kib();
  for (int i = 1; i <= 12; ++i) {
    ctx.bind(1500 + i, 1500);
    glClear(GL_COLOR_BUFFER_BIT);
    ctx.finish();
  }
  const long grown_mib = (resident_kib() - before) / 1024;
  EXPECT_LT(grown_mib, 50) << "12 sizes of 1500 x 1500 px (9 MB a buffer) grew RSS by " << grown_mib
                           << " MiB";
#endif
}
