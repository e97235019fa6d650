// Test helpers: synthetic cameras looking at a point, for geometry tests.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "common/camera/camera.h"

namespace mocap::testing {

// A camera at `center_in_world` looking at `target_in_world`, with world Z up appearing as
// image up (camera -Y). 640x480, fx = fy = 500 unless given.
inline Camera LookAtCamera(const Eigen::Vector3d& center_in_world,
                           const Eigen::Vector3d& target_in_world, double focal_px = 500,
                           Distortion distortion = {}) {
  Camera cam;
  cam.image_width = 640;
  cam.image_height = 480;
  cam.intrinsics = {focal_px, focal_px, 319.5, 239.5, 0};
  cam.distortion = distortion;
  cam.rotation_cam_from_world =
      RotationCamFromWorldLookingAt(center_in_world, target_in_world).value();  // never vertical
  cam.translation_cam_from_world = -cam.rotation_cam_from_world * center_in_world;
  return cam;
}

// The reconstruction tests' rig: four such cameras 4 m from (0, 0, 1) on the +X, +Y, -X, -Y
// axes, 2 m high, looking at it (metres, Z up).
inline std::vector<std::unique_ptr<Camera>> FourCamerasAroundTheOrigin() {
  const Eigen::Vector3d target(0, 0, 1);
  std::vector<std::unique_ptr<Camera>> cameras;
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(4, 0, 2), Eigen::Vector3d(0, 4, 2),
                                   Eigen::Vector3d(-4, 0, 2), Eigen::Vector3d(0, -4, 2)}) {
    cameras.push_back(std::make_unique<Camera>(LookAtCamera(c, target)));
  }
  return cameras;
}

}  // namespace mocap::testing
