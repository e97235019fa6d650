#include "server/render/projector.h"

#include <algorithm>
#include <cmath>

namespace mocap {
namespace {

constexpr double kNearM = 0.05;

}  // namespace

Projector::Projector(Camera camera_m) : camera_(std::move(camera_m)) {
  if (camera_.distortion.IsZero()) return;
  double r2 = 0;
  const double w = camera_.image_width - 1, h = camera_.image_height - 1;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(0, 0), Eigen::Vector2d(w, 0),
                                       Eigen::Vector2d(0, h), Eigen::Vector2d(w, h)}) {
    if (auto n = camera_.NormalizedFromPixel(corner)) r2 = std::max(r2, n->squaredNorm());
  }
  max_radius2_ = r2 > 0 ? 1.25 * 1.25 * r2 : 1.0;
}

std::optional<Eigen::Vector2d> Projector::FromCam(const Eigen::Vector3d& point_in_cam) const {
  if (point_in_cam.z() < kNearM * 0.999) return std::nullopt;
  const Eigen::Vector2d normalized = point_in_cam.head<2>() / point_in_cam.z();
  if (normalized.squaredNorm() > max_radius2_) return std::nullopt;
  return camera_.PixelFromNormalized(normalized);
}

std::optional<Eigen::Vector2d> Projector::Point(const Eigen::Vector3d& point_in_world) const {
  return FromCam(camera_.PointInCam(point_in_world));
}

std::vector<std::vector<Eigen::Vector2d>> Projector::Segment(const Eigen::Vector3d& a_in_world,
                                                             const Eigen::Vector3d& b_in_world,
                                                             double max_piece_m) const {
  std::vector<std::vector<Eigen::Vector2d>> lines;
  Eigen::Vector3d a = camera_.PointInCam(a_in_world), b = camera_.PointInCam(b_in_world);
  if (a.z() < kNearM && b.z() < kNearM) return lines;
  if (a.z() < kNearM) std::swap(a, b);
  if (b.z() < kNearM) b = a + (b - a) * ((a.z() - kNearM) / (a.z() - b.z()));  // clip at near
  const int pieces = camera_.distortion.IsZero()
                         ? 1
                         : std::clamp(static_cast<int>(std::ceil((b - a).norm() / max_piece_m)),
                                      1, 400);
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i <= pieces; ++i) {
    const auto pixel = FromCam(a + (b - a) * (static_cast<double>(i) / pieces));
    if (pixel) {
      line.push_back(*pixel);
    } else if (!line.empty()) {
      if (line.size() > 1) lines.push_back(std::move(line));
      line.clear();
    }
  }
  if (line.size() > 1) lines.push_back(std::move(line));
  return lines;
}

}  // namespace mocap
