// The synthetic studio's observation model: what a virtual camera sees of a recorded take.
//
// Shared by the client's synthetic camera (which rasterizes what this says is drawn) and by the
// studio's evaluation (which needs the very same decisions to count lost markers and to compute
// the ideal triangulation with the same noise and dropout). Every random decision is a pure
// function of (seed, frame, marker) through a counter-based hash, so the two agree exactly
// without sharing state, and a frame can be observed in any order.
//
// Frames and units: markers in world metres, Z up (see TakeToWorldMetres); pixels as in
// common/camera/camera.h (distorted).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/camera/camera.h"
#include "common/formats/marker_take.h"

namespace mocap {

struct SyntheticViewOptions {
  double marker_diameter_m = 0.025;  // physical marker size (25 mm body markers)
  double noise_px = 0;               // std dev of the offset of each drawn centre, per frame
  double dropout = 0;                // probability that a marker is hidden in a frame
  uint64_t seed = 1;                 // differs per camera
};

struct SyntheticMarkerView {
  bool drawn = false;            // in front of the camera, inside the image, not dropped out
  bool dropped = false;          // hidden by the dropout draw
  Eigen::Vector2d true_pixel{0, 0};   // exact projection of the marker centre
  Eigen::Vector2d drawn_pixel{0, 0};  // true_pixel + noise: where the disc is drawn
  double radius_px = 0;          // projected radius of the marker sphere
};

// One entry per marker of `markers_in_world_m` (NaN = not in the take this frame: not drawn).
std::vector<SyntheticMarkerView> ObserveSyntheticFrame(
    const Camera& camera_in_metres, const std::vector<Eigen::Vector3d>& markers_in_world_m,
    uint64_t frame, const SyntheticViewOptions& options);

// The take in world metres, Z up: millimetres converted, a Y-up take rotated with
// (x, y, z) -> (x, -z, y). NaN (missing) stays NaN.
MarkerTake TakeToWorldMetres(const MarkerTake& take);

// Counter-based random numbers (splitmix64 of the key): uniform in [0,1) and standard normal.
double HashUniform(uint64_t seed, uint64_t a, uint64_t b, uint64_t stream);
double HashGaussian(uint64_t seed, uint64_t a, uint64_t b, uint64_t stream);

}  // namespace mocap
