// Pinhole camera with OpenCV's 5-parameter lens distortion.
//
// Frames and units:
// - world: right-handed, Z up; lengths in `units` (metres unless the file said otherwise).
// - camera: OpenCV convention, X right, Y down, Z forward (optical axis); point_in_cam =
//   cam_from_world * point_in_world, with cam_from_world = [R | t] ("world to camera").
// - normalized: (x/z, y/z) of a point in the camera frame, before distortion.
// - pixel: image pixels, origin at the centre of the top-left pixel, x right, y down.
//   "ideal" pixels are K * normalized, i.e. what a distortion-free lens would have seen.
//
// Failure: projection of a point at or behind the camera returns std::nullopt; undistortion
// of a pixel that does not converge returns std::nullopt. Nothing here throws on data.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <array>
#include <optional>
#include <string>

namespace mocap {

using Matrix34d = Eigen::Matrix<double, 3, 4>;

enum class LengthUnit { kMetre, kMillimetre };

// "m" or "mm"; std::nullopt for anything else.
std::optional<LengthUnit> ParseLengthUnit(const std::string& text);
const char* LengthUnitName(LengthUnit unit);
// Metres per unit: 1 for metres, 0.001 for millimetres.
double MetresPerUnit(LengthUnit unit);

// OpenCV order: k1, k2, p1, p2, k3.
struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool IsZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

struct Intrinsics {
  double fx = 1, fy = 1, cx = 0, cy = 0, skew = 0;  // pixels
  Eigen::Matrix3d K() const;
};

struct Camera {
  int image_width = 0;   // pixels
  int image_height = 0;  // pixels
  Intrinsics intrinsics;
  Distortion distortion;
  Eigen::Matrix3d rotation_cam_from_world = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_cam_from_world = Eigen::Vector3d::Zero();  // in `units`
  LengthUnit units = LengthUnit::kMetre;
  std::optional<double> rms_px;  // reprojection RMS of the calibration, when known

  // P = K [R | t]: maps homogeneous world points to homogeneous ideal (undistorted) pixels.
  Matrix34d ProjectionMatrix() const;
  // [R | t]: maps homogeneous world points to homogeneous normalized coordinates.
  Matrix34d CamFromWorld() const;
  // Camera centre in world coordinates (-R^T t), in `units`.
  Eigen::Vector3d CenterInWorld() const;
  Eigen::Vector3d PointInCam(const Eigen::Vector3d& point_in_world) const;

  // World point to distorted pixel; nullopt if the point is not in front of the camera.
  std::optional<Eigen::Vector2d> ProjectToPixel(const Eigen::Vector3d& point_in_world) const;
  // The same, with d(pixel)/d(point_in_world) (pixels per world unit) in `jacobian`.
  std::optional<Eigen::Vector2d> ProjectToPixel(const Eigen::Vector3d& point_in_world,
                                                Eigen::Matrix<double, 2, 3>* jacobian) const;
  // Normalized coordinates to distorted pixel (applies the lens model, then K).
  Eigen::Vector2d PixelFromNormalized(const Eigen::Vector2d& normalized) const;
  // Distorted pixel to normalized coordinates (inverts the lens model iteratively).
  std::optional<Eigen::Vector2d> NormalizedFromPixel(const Eigen::Vector2d& pixel) const;
  // Distorted pixel to ideal pixel (K * normalized).
  std::optional<Eigen::Vector2d> UndistortPixel(const Eigen::Vector2d& pixel) const;

  // The same camera with its translation expressed in `target` units.
  Camera InUnits(LengthUnit target) const;
  bool InImage(const Eigen::Vector2d& pixel) const;
};

// Applies the distortion model to normalized coordinates.
Eigen::Vector2d Distort(const Distortion& d, const Eigen::Vector2d& normalized);
// d Distort / d normalized at `normalized`.
Eigen::Matrix2d DistortJacobian(const Distortion& d, const Eigen::Vector2d& normalized);

// The rotation of a camera at `center_in_world` looking at `target_in_world`, the image's up
// along the world's +Z (Z up): rows x (image right), y (image down), z (optical axis).
// nullopt when the two points coincide or the camera looks straight up or down.
std::optional<Eigen::Matrix3d> RotationCamFromWorldLookingAt(
    const Eigen::Vector3d& center_in_world, const Eigen::Vector3d& target_in_world);

}  // namespace mocap
