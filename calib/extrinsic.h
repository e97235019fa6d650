// A camera's pose from one view of the board (cv::solvePnP, iterative, on distorted corners).
// The world frame is the board's (calib/board.h WorldFromBoardRotation: origin at the first
// inner corner, X along the columns, Y against the rows, Z out of the printed face, so Z is up
// for a board lying face up on the floor). Lengths in metres.
//
// Failure: an Error when solvePnP fails or the board is behind the camera. Threading: pure.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "calib/board.h"
#include "common/camera/camera.h"
#include "common/util/status.h"

namespace mocap::calib {

struct ExtrinsicResult {
  Camera camera;  // the input intrinsics with rotation/translation cam_from_world set, metres
  double rms_px = 0;
  std::vector<cv::Point2f> reprojected_px;
};

StatusOr<ExtrinsicResult> EstimateExtrinsic(const Camera& camera,
                                            const std::vector<cv::Point2f>& corners_px,
                                            const BoardSpec& board);

// Board corners in the world frame the board defines (metres).
std::vector<cv::Point3d> BoardCornersInWorld(const BoardSpec& board);

}  // namespace mocap::calib
