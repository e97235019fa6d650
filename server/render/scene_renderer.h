// The one drawing code path of both back-ends (GLFW window and OSMesa buffer): legacy OpenGL
// 1.x immediate mode, which every compatibility context has.
//
// How: every world point is projected on the CPU through the view's Camera (projector.h, lens
// distortion included) and drawn in viewport pixels under an orthographic projection, so a
// marker seen through a calibrated camera lands on the pixel that camera saw it at. The free view
// is the same path with a distortion-free orbit camera. Draw order (no depth test): floor grid
// and axes, camera frusta, bones, markers, then text (text_overlay.h) as one texture.
// A camera view whose aspect differs from the viewport is letterboxed (scaled uniformly).
// Units: world metres (Z up); viewport pixels, origin top-left.
// Threading: use on the thread where the back-end's context is current. Release() deletes the
// GL texture and must run while that context is still current.
#pragma once

#include <opencv2/core.hpp>

#include "server/render/gl_api.h"
#include "server/render/projector.h"
#include "server/render/scene.h"
#include "server/render/text_overlay.h"
#include "server/render/view.h"

namespace mocap {

// Where image pixel (u, v) of the view's camera lands in the viewport.
struct ImageToViewport {
  double scale = 1, offset_x = 0, offset_y = 0;
  Eigen::Vector2d operator()(const Eigen::Vector2d& pixel) const {
    return {offset_x + scale * (pixel.x() + 0.5), offset_y + scale * (pixel.y() + 0.5)};
  }
};

// The camera a view renders through at this viewport size, and the image-to-viewport mapping.
Camera ViewCamera(const Scene& scene, const RenderView& view, int width_px, int height_px);
ImageToViewport FitImage(const Camera& camera, int width_px, int height_px);

class SceneRenderer {
 public:
  explicit SceneRenderer(GlApi gl) : gl_(gl) {}
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  void Draw(const Scene& scene, const RenderView& view, int width_px, int height_px);
  void Release();
  const GlApi& gl() const { return gl_; }

 private:
  struct Frame;  // per-draw state (projector, mapping, overlay)
  void DrawGrid(const Frame& f, const Scene& scene);
  void DrawCameras(const Frame& f, const Scene& scene, int viewed_camera);
  void DrawBones(const Frame& f, const Scene& scene);
  void DrawMarkers(const Frame& f, const Scene& scene);
  void DrawHud(const Frame& f, const Scene& scene, const std::string& view_name);
  void Polyline(const Frame& f, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Rgba colour,
                float width_px);
  void Disc(const Eigen::Vector2d& centre_px, double radius_px, Rgba fill, Rgba outline,
            bool hollow);
  void DrawOverlay(const TextOverlay& overlay);

  GlApi gl_;
  TextOverlay overlay_;
  unsigned texture_ = 0;
};

}  // namespace mocap
