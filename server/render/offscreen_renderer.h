// The headless back-end: an OSMesa (Mesa software, llvmpipe) context rendering into a buffer in
// memory, so no display, X server or GPU is needed. Same drawing code as the window
// (scene_renderer.h).
//
// Units: image pixels; Render returns a BGR cv::Mat (CV_8UC3), row 0 at the top, ready for
// cv::imwrite. Threading: bound to the creating thread; Render makes its context current and
// releases it afterwards, so a GLFW window on the same thread keeps working.
// Failure: Create returns an Error when the size is out of range (16..8192 px a side) or OSMesa
// cannot create a context.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "common/util/status.h"
#include "server/render/scene.h"
#include "server/render/view.h"

namespace mocap {

class SceneRenderer;

class OffscreenRenderer {
 public:
  static StatusOr<std::unique_ptr<OffscreenRenderer>> Create(int width_px, int height_px);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  cv::Mat Render(const Scene& scene, const RenderView& view);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  OffscreenRenderer(int width_px, int height_px);
  bool MakeCurrent();

  int width_, height_;
  void* context_ = nullptr;  // OSMesaContext
  std::vector<unsigned char> buffer_;  // RGBA, row 0 at the bottom
  std::unique_ptr<SceneRenderer> renderer_;
};

}  // namespace mocap
