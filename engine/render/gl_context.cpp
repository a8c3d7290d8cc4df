#include "render/gl_context.hpp"

#include "core/error.hpp"

#include <GL/osmesa.h>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>

namespace wb::render {

namespace {
osmesa_context *create_context() {
  // RGBA, no depth, stencil or accumulation buffer: plots are drawn in painter's order
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_COMPAT_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         2,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         1,
                         0};
  osmesa_context *ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx)
    throw SimError(ErrorKind::kIo, "", "OSMesa could not create an off-screen GL context");
  return ctx;
}
} // namespace

GlContext::GlContext() {
  prefer_single_thread_rasterizer();
  ctx_ = create_context();
}

// llvmpipe rasterizes in the calling thread with LP_NUM_THREADS=0: plots are small, and the
// service parallelises over plots (one context per rendering thread), so extra rasterizer
// threads only compete for the same cores (docs/PERFORMANCE.md "Plots")
void prefer_single_thread_rasterizer() {
  static std::once_flag once;
  std::call_once(once, [] { ::setenv("LP_NUM_THREADS", "0", 0); });
}

GlContext::~GlContext() {
  if (ctx_)
    OSMesaDestroyContext(ctx_);
}

int GlContext::max_size() { return 16384; }

void GlContext::bind(int width, int height) {
  if (width <= 0 || height <= 0 || width > max_size() || height > max_size())
    throw SimError(ErrorKind::kInvalidInput, "",
                   "image size " + std::to_string(width) + "x" + std::to_string(height) +
                       " px is outside 1.." + std::to_string(max_size()));
  if (ctx_ && width_ != 0 && (width != width_ || height != height_)) {
    // Mesa 22's OSMesa keeps the colour buffers of every size a context was made current
    // with until the context is destroyed (about 4 bytes a pixel per distinct size): a new
    // size gets a new context, so memory stays bounded by the largest plot
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(ctx_);
    ctx_ = create_context();
  }
  const std::size_t need = std::size_t(width) * std::size_t(height) * 4;
  if (buffer_.size() < need)
    buffer_.resize(need);
  if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width, height))
    throw SimError(ErrorKind::kIo, "", "OSMesaMakeCurrent failed");
  OSMesaPixelStore(OSMESA_Y_UP, 0); // row 0 of the buffer is the top of the image
  width_ = width;
  height_ = height;
}

void GlContext::finish() { glFinish(); }

GlContext &thread_context() {
  thread_local std::unique_ptr<GlContext> ctx;
  if (!ctx)
    ctx = std::make_unique<GlContext>();
  return *ctx;
}

} // namespace wb::render
