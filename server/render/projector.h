// World geometry to image pixels on the CPU, through the full camera model (lens distortion
// included), so that a marker drawn through a calibrated camera lands where that camera saw it.
// Straight world lines bend under distortion: segments are subdivided before projection.
//
// Frames and units: world metres; pixels as in camera.h (origin at the centre of the top-left
// pixel, x right, y down). Points behind the near plane (0.05 m) are clipped; points whose
// normalized radius is beyond the lens model's valid region (1.25 x the image corners') are
// dropped, because the polynomial folds back there and would draw garbage.
// Threading: immutable after construction.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "common/camera/camera.h"

namespace mocap {

class Projector {
 public:
  explicit Projector(Camera camera_m);

  const Camera& camera() const { return camera_; }
  // The pixel of a world point, or nullopt (behind the camera or outside the lens region).
  std::optional<Eigen::Vector2d> Point(const Eigen::Vector3d& point_in_world) const;
  // The image of the segment a-b as polylines (one, or several where parts are dropped); each
  // piece is at most `max_piece_m` long in the world before projection.
  std::vector<std::vector<Eigen::Vector2d>> Segment(const Eigen::Vector3d& a_in_world,
                                                    const Eigen::Vector3d& b_in_world,
                                                    double max_piece_m = 0.05) const;

 private:
  std::optional<Eigen::Vector2d> FromCam(const Eigen::Vector3d& point_in_cam) const;

  Camera camera_;
  double max_radius2_ = 1e18;  // squared normalized radius limit
};

}  // namespace mocap
