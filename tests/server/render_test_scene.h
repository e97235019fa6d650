// A known scene for the renderer tests: one calibrated camera with strong lens distortion and
// five markers (some near the image corners, where distortion moves them by several pixels),
// joined by three bones.
#pragma once

#include <opencv2/core.hpp>

#include "server/render/scene.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap::testing {

inline Camera DistortedCamera() {
  Distortion d;
  d.k1 = -0.28;
  d.k2 = 0.09;
  d.p1 = 0.0012;
  d.p2 = -0.0008;
  return LookAtCamera({4.0, -3.0, 2.2}, {0, 0, 0.9}, 520, d);
}

inline Scene KnownScene() {
  Scene scene;
  scene.cameras = {{"cam0", DistortedCamera()}};
  const Camera& cam = scene.cameras[0].camera_m;
  // Markers at chosen pixels, back-projected at chosen depths, so the test controls where they
  // land in the distorted image.
  const std::vector<std::pair<Eigen::Vector2d, double>> at = {
      {{320, 240}, 5.0}, {{470, 200}, 5.5}, {{590, 430}, 4.8}, {{60, 60}, 5.2}, {{120, 400}, 6.0}};
  for (size_t i = 0; i < at.size(); ++i) {
    const Eigen::Vector2d n = *cam.NormalizedFromPixel(at[i].first);
    const Eigen::Vector3d in_cam = at[i].second * Eigen::Vector3d(n.x(), n.y(), 1);
    const Eigen::Vector3d in_world =
        cam.rotation_cam_from_world.transpose() * (in_cam - cam.translation_cam_from_world);
    scene.marker_names.push_back("M" + std::to_string(i));
    scene.markers.push_back(SceneMarker{in_world, MarkerState::kTracked});
  }
  scene.bones = {{0, 1}, {1, 2}, {3, 4}};
  scene.hud.markers_total = 5;
  scene.hud.markers_tracked = 5;
  return scene;
}

// Pixels (BGR image) within `tolerance` of `rgb` in every channel.
inline bool Near(const cv::Vec3b& bgr, int r, int g, int b, int tolerance) {
  return std::abs(bgr[2] - r) <= tolerance && std::abs(bgr[1] - g) <= tolerance &&
         std::abs(bgr[0] - b) <= tolerance;
}

// Centroid of the pixels of colour `rgb` in a (2*half+1)^2 window around `centre`.
inline std::optional<Eigen::Vector2d> ColourCentroid(const cv::Mat& bgr, const Eigen::Vector2d& c,
                                                     int half, int r, int g, int b) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  const int cx = static_cast<int>(std::lround(c.x())), cy = static_cast<int>(std::lround(c.y()));
  for (int y = cy - half; y <= cy + half; ++y) {
    for (int x = cx - half; x <= cx + half; ++x) {
      if (x < 0 || y < 0 || x >= bgr.cols || y >= bgr.rows) continue;
      if (Near(bgr.at<cv::Vec3b>(y, x), r, g, b, 30)) {
        sum += Eigen::Vector2d(x, y);
        ++n;
      }
    }
  }
  if (n < 5) return std::nullopt;
  return sum / n;
}

}  // namespace mocap::testing
