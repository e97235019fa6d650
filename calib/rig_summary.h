// Human and JSON summaries of a set of cameras (used by `check`, `rig`, `synth-rig`): image
// sizes, focal lengths, centres in the world, baselines (distances between centres).
//
// Units: pixels for intrinsics; centres and baselines in metres (cameras in mm are converted).
// Threading: pure functions.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/camera/camera_io.h"

namespace mocap::calib {

struct Baseline {
  std::string a, b;
  double distance_m = 0;
};

std::vector<Baseline> Baselines(const std::vector<NamedCamera>& cameras);

// Lines like "cam0  640x480  fx 448.1 fy 448.1  c (319.5, 239.5)  centre (6.000, 0.000, 2.000) m".
std::string RigSummaryText(const std::vector<NamedCamera>& cameras);
nlohmann::json RigSummaryJson(const std::vector<NamedCamera>& cameras);
nlohmann::json CameraJson(const NamedCamera& camera);
// image_width, image_height, fx_px, fy_px, cx_px, cy_px and distortion [k1, k2, p1, p2, k3].
nlohmann::json IntrinsicsJson(const Camera& camera);

}  // namespace mocap::calib
