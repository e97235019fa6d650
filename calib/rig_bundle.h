// Bundle adjustment of a rig with Ceres (used by calib/rig.cc; see calib/rig.h for the model).
// Parameter layout: per camera 9 intrinsics (fx fy cx cy k1 k2 p1 p2 k3) and a pose
// cam_from_ref (angle-axis, translation in metres; camera 0's is held at identity); per moment a
// pose ref_from_board. Residuals: distorted-pixel errors of every detected corner, Huber loss.
// Threading: pure function. Failure: false when Ceres reports no usable solution.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "calib/rig.h"

namespace mocap::calib {

using PoseParams = std::array<double, 6>;       // angle-axis (3), translation (3)
using IntrinsicParams = std::array<double, 9>;  // fx fy cx cy k1 k2 p1 p2 k3

struct BundleProblem {
  std::vector<IntrinsicParams> intrinsics;              // per camera
  std::vector<PoseParams> cam_from_ref;                 // per camera, [0] fixed
  std::vector<std::optional<PoseParams>> ref_from_board;  // per moment
};

bool RunBundleAdjustment(const std::vector<RigCameraInput>& inputs, const BoardSpec& board,
                         const RigOptions& options, BundleProblem* problem, std::string* report);

// Distorted pixel of board point (u, v, 0) under the parameters (the model of the residual).
cv::Point2d ProjectBoardPoint(const IntrinsicParams& intrinsics, const PoseParams& cam_from_ref,
                              const PoseParams& ref_from_board, double u, double v);

PoseParams PoseFromIsometry(const Eigen::Isometry3d& pose);
Eigen::Isometry3d IsometryFromPose(const PoseParams& pose);

}  // namespace mocap::calib
