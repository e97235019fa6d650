// OSMesa only: this translation unit must not include GLFW or GLX headers (gl_api.h says why).
#include "server/render/offscreen_renderer.h"

#include <GL/osmesa.h>

#include <opencv2/imgproc.hpp>

#include "server/render/scene_renderer.h"

namespace mocap {

StatusOr<std::unique_ptr<OffscreenRenderer>> OffscreenRenderer::Create(int width_px,
                                                                        int height_px) {
  if (width_px < 16 || height_px < 16 || width_px > 8192 || height_px > 8192) {
    return Error{"snapshot size " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                 ": each side must be 16..8192 px"};
  }
  std::unique_ptr<OffscreenRenderer> r(new OffscreenRenderer(width_px, height_px));
  r->context_ = OSMesaCreateContextExt(OSMESA_RGBA, 16, 0, 0, nullptr);
  if (r->context_ == nullptr) return Error{"OSMesa: cannot create an off-screen GL context"};
  r->buffer_.assign(static_cast<size_t>(width_px) * height_px * 4, 0);
  if (!r->MakeCurrent()) return Error{"OSMesa: cannot make the off-screen context current"};
  auto api = LoadGlApi([](const char* name) {
    return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name));
  });
  if (!api.ok()) return Error{"OSMesa: " + api.error()};
  r->renderer_ = std::make_unique<SceneRenderer>(*api);
  return r;
}

OffscreenRenderer::OffscreenRenderer(int width_px, int height_px)
    : width_(width_px), height_(height_px) {}

OffscreenRenderer::~OffscreenRenderer() {
  if (context_ == nullptr) return;
  if (renderer_ && MakeCurrent()) renderer_->Release();
  OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(static_cast<OSMesaContext>(context_));
}

bool OffscreenRenderer::MakeCurrent() {
  return OSMesaMakeCurrent(static_cast<OSMesaContext>(context_), buffer_.data(), GL_UNSIGNED_BYTE,
                           width_, height_) == GL_TRUE;
}

cv::Mat OffscreenRenderer::Render(const Scene& scene, const RenderView& view) {
  cv::Mat bgr;
  if (!MakeCurrent()) return bgr;
  renderer_->Draw(scene, view, width_, height_);
  renderer_->gl().Finish();
  OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  const cv::Mat rgba(height_, width_, CV_8UC4, buffer_.data());
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  cv::flip(bgr, bgr, 0);  // OSMesa's row 0 is the bottom
  return bgr;
}

}  // namespace mocap
