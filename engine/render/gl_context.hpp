#pragma once
// An off-screen OpenGL context (Mesa OSMesa, software rasterizer): no display, no GPU. The
// context renders into a buffer this object owns; one context per thread, reused between
// plots (thread_context()). Throws SimError(kIo) when OSMesa cannot create a context.
#include <cstdint>
#include <vector>

struct osmesa_context;

namespace wb::render {

class GlContext {
public:
  GlContext();
  ~GlContext();
  GlContext(const GlContext &) = delete;
  GlContext &operator=(const GlContext &) = delete;

  // makes the context current on this thread with a width x height RGBA buffer (row 0 at the
  // top); the buffer is reused when the size does not grow
  void bind(int width, int height);
  // waits for rendering to finish; the pixels are then in pixels() (RGBA, row 0 at the top)
  void finish();
  std::uint8_t *pixels() { return buffer_.data(); }
  int width() const { return width_; }
  int height() const { return height_; }
  static int max_size();

private:
  osmesa_context *ctx_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  int width_ = 0, height_ = 0;
};

// this thread's context, created on first use and destroyed when the thread ends
GlContext &thread_context();

// sets LP_NUM_THREADS=0 (llvmpipe rasterizes in the calling thread) unless the environment
// sets it; Mesa reads it at its first context. Call from main() before threads start (setenv
// is not safe against concurrent getenv); GlContext calls it too, once, as a fallback.
void prefer_single_thread_rasterizer();

} // namespace wb::render
