// A virtual rig for the synthetic studio (`mocap-calib synth-rig`): N cameras evenly spaced on a
// horizontal circle around the vertical axis through the look-at point, all looking at it.
//
// Frames and units: world in metres, Z up. Camera i sits at angle 2*pi*i/N from world +X
// (counter-clockwise seen from above), at (look_at.x + R cos a, look_at.y + R sin a, height).
// Each camera looks at `look_at` with image up = world Z up (camera X = forward x world Z, so
// image x points right); fx = fy = (width / 2) / tan(hfov / 2); principal point at the image
// centre ((width - 1) / 2, (height - 1) / 2) in the pixel convention of common/camera/camera.h;
// distortion k1 only (default 0).
// Jitter (seeded, deterministic): each centre moves by up to +-jitter_position_m per axis and
// the viewing direction turns by up to +-jitter_angle_deg about each camera axis.
//
// Failure: an Error for a value out of range (named). Threading: pure function.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/camera/camera.h"
#include "common/util/status.h"

namespace mocap::calib {

struct SynthRigOptions {
  int cameras = 5;
  double radius_m = 6;
  double height_m = 2;
  Eigen::Vector3d look_at_in_world{0, 0, 1};
  int image_width = 640;
  int image_height = 480;
  double hfov_deg = 70;
  double k1 = 0;
  bool jitter = false;
  double jitter_position_m = 0.05;
  double jitter_angle_deg = 1.0;
  uint64_t seed = 1;
};

// The camera at `center_in_world` looking at `target_in_world`, image up = world Z up.
// Fails if the viewing direction is vertical.
StatusOr<Camera> LookAt(const Eigen::Vector3d& center_in_world,
                        const Eigen::Vector3d& target_in_world, int image_width,
                        int image_height, double hfov_deg);

StatusOr<std::vector<Camera>> MakeSynthRig(const SynthRigOptions& options);

}  // namespace mocap::calib
