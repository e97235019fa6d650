#include "server/render/snapshot.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "common/util/atomic_file.h"

namespace mocap {

StatusOr<cv::Size> ParseSnapshotSize(const std::string& text) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 8192 ||
      h > 8192) {
    return Error{"--snapshot-size " + text + ": expected WxH, 16..8192 px a side (e.g. 1280x720)"};
  }
  return cv::Size(w, h);
}

std::vector<SceneCamera> SceneCameras(const std::vector<NamedCamera>& cameras) {
  std::vector<SceneCamera> out;
  for (const NamedCamera& c : cameras) out.push_back({c.name, c.camera.InUnits(LengthUnit::kMetre)});
  return out;
}

StatusOr<Frame3D> FrameFromTake(const MarkerTake& take, int index) {
  if (index < 0 || index >= take.frame_count()) {
    return Error{"frame " + std::to_string(index) + ": the take has frames 0.." +
                 std::to_string(take.frame_count() - 1)};
  }
  Frame3D frame;
  frame.sequence = static_cast<uint64_t>(index);
  const double to_m = MetresPerUnit(take.units);
  for (int m = 0; m < take.marker_count(); ++m) {
    Marker3D marker;
    if (take.IsVisible(index, m)) {
      Eigen::Vector3d p = take.positions[index][m] * to_m;
      if (take.up_axis == UpAxis::kY) p = Eigen::Vector3d(p.z(), p.x(), p.y());  // Y up -> Z up
      marker.position_m = p;
    }
    frame.markers.push_back(marker);
  }
  return frame;
}

StatusOr<cv::Mat> Snapshotter::Render(Scene scene, const std::string& view_name, int width_px,
                                      int height_px) {
  auto index = FindViewCamera(view_name, scene.cameras);
  if (!index.ok()) return Error{index.error()};
  RenderView view;
  view.camera_index = *index;
  if (view.is_free()) view.orbit = FitOrbitView(scene);
  if (width_px <= 0 || height_px <= 0) {
    width_px = view.is_free() ? 1280 : scene.cameras[*index].camera_m.image_width;
    height_px = view.is_free() ? 720 : scene.cameras[*index].camera_m.image_height;
  }
  scene.hud.view_name = view_name;
  auto& renderer = renderers_[{width_px, height_px}];
  if (!renderer) {
    auto created = OffscreenRenderer::Create(width_px, height_px);
    if (!created.ok()) return Error{created.error()};
    renderer = std::move(*created);
  }
  return renderer->Render(scene, view);
}

StatusOr<cv::Mat> RenderFrameSnapshot(const Frame3D& frame,
                                      const std::optional<MarkerSet>& marker_set,
                                      const std::vector<NamedCamera>& cameras,
                                      const std::string& view_name,
                                      const SnapshotOptions& options) {
  Scene scene = SceneFromFrame(frame, marker_set, SceneCameras(cameras), options.low_quality_px);
  const HudInfo from_frame = scene.hud;
  scene.hud = options.hud;
  scene.hud.markers_tracked = from_frame.markers_tracked;
  scene.hud.markers_total = from_frame.markers_total;
  scene.hud.sequence = from_frame.sequence;
  if (scene.hud.latency_ms < 0) scene.hud.latency_ms = from_frame.latency_ms;
  scene.show_names = options.show_names;
  Snapshotter snapshotter;
  return snapshotter.Render(std::move(scene), view_name, options.width_px, options.height_px);
}

Status WritePng(const std::string& png_path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (image.empty() || !cv::imencode(".png", image, bytes)) {
    return Error{png_path + ": cannot encode the snapshot as PNG"};
  }
  return WriteFileAtomically(png_path, std::string(bytes.begin(), bytes.end()));
}

Status WriteFrameSnapshot(const std::string& png_path, const Frame3D& frame,
                          const std::optional<MarkerSet>& marker_set,
                          const std::vector<NamedCamera>& cameras, const std::string& view_name,
                          const SnapshotOptions& options) {
  auto image = RenderFrameSnapshot(frame, marker_set, cameras, view_name, options);
  if (!image.ok()) return Error{image.error()};
  return WritePng(png_path, *image);
}

}  // namespace mocap
