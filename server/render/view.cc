#include "server/render/view.h"

#include <algorithm>
#include <cmath>

namespace mocap {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Radians(double deg) { return deg * kPi / 180.0; }

}  // namespace

void OrbitView::Orbit(double dx_px, double dy_px) {
  azimuth_deg -= 0.3 * dx_px;
  elevation_deg = std::clamp(elevation_deg + 0.3 * dy_px, -89.0, 89.0);
}

void OrbitView::Pan(double dx_px, double dy_px, int viewport_height_px) {
  const Camera cam = ToCamera(viewport_height_px, std::max(1, viewport_height_px));
  const double metres_per_px = distance_m / cam.intrinsics.fy;
  const Eigen::Vector3d right = cam.rotation_cam_from_world.row(0).transpose();
  const Eigen::Vector3d down = cam.rotation_cam_from_world.row(1).transpose();
  target_m += metres_per_px * (-dx_px * right - dy_px * down);
}

void OrbitView::Zoom(double steps) {
  distance_m = std::clamp(distance_m * std::pow(0.9, steps), 0.2, 200.0);
}

Eigen::Vector3d OrbitView::EyeInWorld() const {
  const double az = Radians(azimuth_deg), el = Radians(elevation_deg);
  return target_m + distance_m * Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                 std::cos(el) * std::sin(az), std::sin(el));
}

Camera OrbitView::ToCamera(int width_px, int height_px) const {
  Camera cam;
  cam.image_width = width_px;
  cam.image_height = height_px;
  const double f = 0.5 * height_px / std::tan(0.5 * Radians(fov_y_deg));
  cam.intrinsics = {f, f, 0.5 * (width_px - 1), 0.5 * (height_px - 1), 0};
  const Eigen::Vector3d eye = EyeInWorld();
  // Orbit() keeps the elevation within +-89 degrees: the view is never vertical.
  cam.rotation_cam_from_world =
      RotationCamFromWorldLookingAt(eye, target_m).value_or(Eigen::Matrix3d::Identity());
  cam.translation_cam_from_world = -cam.rotation_cam_from_world * eye;
  return cam;
}

StatusOr<int> FindViewCamera(const std::string& view_name,
                             const std::vector<SceneCamera>& cameras) {
  if (view_name == "free") return -1;
  std::string names;
  for (size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].name == view_name) return static_cast<int>(i);
    names += (names.empty() ? "" : " ") + cameras[i].name;
  }
  return Error{"--view " + view_name + ": no such camera (have: free" +
               (names.empty() ? "" : " " + names) + ")"};
}

std::string ViewName(const RenderView& view, const std::vector<SceneCamera>& cameras) {
  if (view.is_free() || view.camera_index >= static_cast<int>(cameras.size())) return "free";
  return cameras[view.camera_index].name;
}

OrbitView FitOrbitView(const Scene& scene) {
  OrbitView orbit;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  int n = 0;
  for (const auto& m : scene.markers) {
    if (!m) continue;
    lo = lo.cwiseMin(m->position_m);
    hi = hi.cwiseMax(m->position_m);
    ++n;
  }
  if (n == 0) {
    for (const SceneCamera& c : scene.cameras) {
      const Eigen::Vector3d centre = c.camera_m.CenterInWorld();
      lo = lo.cwiseMin(Eigen::Vector3d(centre.x(), centre.y(), 0));
      hi = hi.cwiseMax(Eigen::Vector3d(centre.x(), centre.y(), 1.8));
      ++n;
    }
  }
  if (n == 0) return orbit;
  orbit.target_m = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1.0);
  orbit.distance_m = std::clamp(2.6 * radius, 2.5, 60.0);
  return orbit;
}

}  // namespace mocap
