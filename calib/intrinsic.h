// Intrinsic calibration of one camera from board views (cv::calibrateCamera, 5-parameter
// distortion k1 k2 p1 p2 k3), with per-view reprojection errors.
//
// Units: pixels for image quantities; board poses in metres, board frame to camera frame
// (see calib/board.h). The returned Camera has identity rotation and zero translation (its
// extrinsics are set by `extrinsic` or `rig`), units metres and rms_px set.
//
// Failure: an Error when fewer than `min_views` views are given or OpenCV fails.
// Threading: pure function.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "calib/board.h"
#include "calib/views.h"
#include "common/camera/camera.h"
#include "common/util/status.h"

namespace mocap::calib {

struct IntrinsicOptions {
  int min_views = 3;
};

struct ViewResult {
  std::string name;
  double rms_px = 0;
  cv::Vec3d rvec_cam_from_board;  // Rodrigues vector
  cv::Vec3d t_cam_from_board_m;
  std::vector<cv::Point2f> detected_px;
  std::vector<cv::Point2f> reprojected_px;
};

struct IntrinsicResult {
  Camera camera;
  double rms_px = 0;  // over all corners of all views
  std::vector<ViewResult> views;
};

StatusOr<IntrinsicResult> CalibrateIntrinsics(const std::vector<BoardView>& views,
                                              const BoardSpec& board, cv::Size image_size,
                                              const IntrinsicOptions& options = {});

// Conversions between the Camera model and OpenCV matrices.
cv::Mat CameraMatrixOf(const Camera& camera);
cv::Mat DistortionOf(const Camera& camera);
// Per-view RMS (px) of `detected` against the projection of the board at the given pose.
double ViewRmsPx(const std::vector<cv::Point2f>& detected, const std::vector<cv::Point2f>& reprojected);

}  // namespace mocap::calib
