// N-view linear triangulation (DLT) of one point.
//
// Input: two or more observations, each a camera (any units, all the same) and the pixel where
// that camera saw the point (distorted, as measured). Each pixel is undistorted to normalized
// coordinates first, so the linear system is built from [R | t] and is well conditioned
// (equivalent to Hartley's normalization for calibrated cameras); rows are scaled to unit norm
// and the system is solved by SVD (Eigen::JacobiSVD of the 4x4 R of its Householder QR).
//
// Output: the point in world coordinates (the cameras' units) and, per observation, the
// reprojection error in pixels against the measured (distorted) pixel.
//
// Failure (std::nullopt, never a garbage point): fewer than 2 observations, a non-finite or
// non-undistortable pixel, rays closer to parallel than `min_angle_deg`, a solution at infinity,
// or a solution behind any of the cameras used.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "common/camera/camera.h"

namespace mocap {

struct Observation {
  const Camera* camera = nullptr;
  Eigen::Vector2d pixel;  // distorted pixel, as measured
};

struct TriangulationOptions {
  // Smallest angle between any two viewing rays for the point to count as determined.
  double min_angle_deg = 1.0;
};

struct TriangulatedPoint {
  Eigen::Vector3d point_in_world;
  std::vector<double> reprojection_error_px;  // one per observation, same order
  double rms_reprojection_error_px = 0;
};

std::optional<TriangulatedPoint> TriangulateDlt(const std::vector<Observation>& observations,
                                                const TriangulationOptions& options = {});

// Largest angle (degrees) between the rays from the camera centres to `point_in_world`.
double MaxRayAngleDeg(const std::vector<const Camera*>& cameras,
                      const Eigen::Vector3d& point_in_world);

// Whether some two of those rays are at least `min_angle_deg` apart (the test TriangulateDlt
// makes): stops at the first such pair, no trigonometry per pair.
bool RaysSpanAtLeastDeg(const std::vector<const Camera*>& cameras,
                        const Eigen::Vector3d& point_in_world, double min_angle_deg);

}  // namespace mocap
