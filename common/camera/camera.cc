#include "common/camera/camera.h"

#include <cmath>

namespace mocap {

std::optional<LengthUnit> ParseLengthUnit(const std::string& text) {
  if (text == "m" || text == "metre" || text == "meter" || text == "metres" || text == "meters")
    return LengthUnit::kMetre;
  if (text == "mm" || text == "millimetre" || text == "millimeter" || text == "millimetres" ||
      text == "millimeters")
    return LengthUnit::kMillimetre;
  return std::nullopt;
}

const char* LengthUnitName(LengthUnit unit) { return unit == LengthUnit::kMetre ? "m" : "mm"; }

double MetresPerUnit(LengthUnit unit) { return unit == LengthUnit::kMetre ? 1.0 : 0.001; }

Eigen::Matrix3d Intrinsics::K() const {
  Eigen::Matrix3d k;
  k << fx, skew, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

Matrix34d Camera::CamFromWorld() const {
  Matrix34d rt;
  rt.leftCols<3>() = rotation_cam_from_world;
  rt.col(3) = translation_cam_from_world;
  return rt;
}

Matrix34d Camera::ProjectionMatrix() const { return intrinsics.K() * CamFromWorld(); }

Eigen::Vector3d Camera::CenterInWorld() const {
  return -rotation_cam_from_world.transpose() * translation_cam_from_world;
}

Eigen::Vector3d Camera::PointInCam(const Eigen::Vector3d& point_in_world) const {
  return rotation_cam_from_world * point_in_world + translation_cam_from_world;
}

Eigen::Vector2d Distort(const Distortion& d, const Eigen::Vector2d& n) {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  return {x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
          y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y};
}

Eigen::Matrix2d DistortJacobian(const Distortion& d, const Eigen::Vector2d& n) {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double radial_d_r2 = d.k1 + r2 * (2 * d.k2 + 3 * r2 * d.k3);
  Eigen::Matrix2d j;
  j(0, 0) = radial + 2 * x * x * radial_d_r2 + 2 * d.p1 * y + 6 * d.p2 * x;
  j(0, 1) = 2 * x * y * radial_d_r2 + 2 * d.p1 * x + 2 * d.p2 * y;
  j(1, 0) = 2 * x * y * radial_d_r2 + 2 * d.p1 * x + 2 * d.p2 * y;
  j(1, 1) = radial + 2 * y * y * radial_d_r2 + 6 * d.p1 * y + 2 * d.p2 * x;
  return j;
}

Eigen::Vector2d Camera::PixelFromNormalized(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = Distort(distortion, normalized);
  return {intrinsics.fx * d.x() + intrinsics.skew * d.y() + intrinsics.cx,
          intrinsics.fy * d.y() + intrinsics.cy};
}

std::optional<Eigen::Vector2d> Camera::ProjectToPixel(const Eigen::Vector3d& point_in_world) const {
  const Eigen::Vector3d p = PointInCam(point_in_world);
  if (!(p.z() > 0)) return std::nullopt;
  return PixelFromNormalized(p.head<2>() / p.z());
}

std::optional<Eigen::Vector2d> Camera::ProjectToPixel(const Eigen::Vector3d& point_in_world,
                                                      Eigen::Matrix<double, 2, 3>* jacobian) const {
  const Eigen::Vector3d p = PointInCam(point_in_world);
  if (!(p.z() > 0)) return std::nullopt;
  const Eigen::Vector2d normalized = p.head<2>() / p.z();
  Eigen::Matrix<double, 2, 3> normalized_d_cam;
  normalized_d_cam << 1 / p.z(), 0, -normalized.x() / p.z(), 0, 1 / p.z(), -normalized.y() / p.z();
  Eigen::Matrix2d pixel_d_distorted;
  pixel_d_distorted << intrinsics.fx, intrinsics.skew, 0, intrinsics.fy;
  *jacobian = pixel_d_distorted * DistortJacobian(distortion, normalized) * normalized_d_cam *
              rotation_cam_from_world;
  return PixelFromNormalized(normalized);
}

std::optional<Eigen::Vector2d> Camera::NormalizedFromPixel(const Eigen::Vector2d& pixel) const {
  if (!pixel.allFinite()) return std::nullopt;
  const double yd = (pixel.y() - intrinsics.cy) / intrinsics.fy;
  const double xd = (pixel.x() - intrinsics.cx - intrinsics.skew * yd) / intrinsics.fx;
  const Eigen::Vector2d distorted(xd, yd);
  if (distortion.IsZero()) return distorted;
  // Gauss-Newton on Distort(n) = distorted, starting from the distorted point itself.
  Eigen::Vector2d n = distorted;
  constexpr double kStep = 1e-7;
  for (int iter = 0; iter < 50; ++iter) {
    const Eigen::Vector2d residual = Distort(distortion, n) - distorted;
    if (residual.norm() < 1e-15) return n;
    Eigen::Matrix2d jacobian;
    for (int c = 0; c < 2; ++c) {
      Eigen::Vector2d step = Eigen::Vector2d::Zero();
      step[c] = kStep;
      jacobian.col(c) =
          (Distort(distortion, n + step) - Distort(distortion, n - step)) / (2 * kStep);
    }
    if (std::abs(jacobian.determinant()) < 1e-12) return std::nullopt;
    n -= jacobian.inverse() * residual;
    if (!n.allFinite()) return std::nullopt;
  }
  if ((Distort(distortion, n) - distorted).norm() < 1e-10) return n;
  return std::nullopt;
}

std::optional<Eigen::Vector2d> Camera::UndistortPixel(const Eigen::Vector2d& pixel) const {
  const auto n = NormalizedFromPixel(pixel);
  if (!n) return std::nullopt;
  return Eigen::Vector2d(intrinsics.fx * n->x() + intrinsics.skew * n->y() + intrinsics.cx,
                         intrinsics.fy * n->y() + intrinsics.cy);
}

Camera Camera::InUnits(LengthUnit target) const {
  Camera out = *this;
  out.translation_cam_from_world *= MetresPerUnit(units) / MetresPerUnit(target);
  out.units = target;
  return out;
}

bool Camera::InImage(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < image_width - 0.5 &&
         pixel.y() < image_height - 0.5;
}

std::optional<Eigen::Matrix3d> RotationCamFromWorldLookingAt(
    const Eigen::Vector3d& center_in_world, const Eigen::Vector3d& target_in_world) {
  const Eigen::Vector3d z = target_in_world - center_in_world;
  if (z.norm() < 1e-9) return std::nullopt;
  const Eigen::Vector3d z_axis = z.normalized();
  const Eigen::Vector3d x = z_axis.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) return std::nullopt;
  const Eigen::Vector3d x_axis = x.normalized();
  Eigen::Matrix3d rotation;
  rotation.row(0) = x_axis;
  rotation.row(1) = z_axis.cross(x_axis);  // points down in the world
  rotation.row(2) = z_axis;
  return rotation;
}

}  // namespace mocap
