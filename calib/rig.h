// Calibration of a rig of cameras that saw the board at the same moments.
//
// 1. Each camera alone: cv::calibrateCamera on its views (calib/intrinsic.h).
// 2. Initial poses: camera 0 is the reference; every other camera's pose relative to a placed
//    camera is the average over their shared moments (breadth-first, so a camera that never
//    shares a moment with camera 0 is placed through another one).
// 3. Bundle adjustment (Ceres, Levenberg-Marquardt, dense Schur complement, Huber loss of
//    `huber_px`) of every camera's intrinsics and distortion (fx fy cx cy k1 k2 p1 p2 k3), every
//    camera's pose but camera 0's, and one board pose per moment.
// 4. World frame: with World::kBoard the board at the first moment camera 0 saw it
//    (calib/board.h WorldFromBoardRotation: origin at the first inner corner, Z out of the
//    printed face, up for a board lying face up on the floor); with World::kCamera0, camera
//    0's frame (X right, Y down, Z forward).
// 5. Accuracy: at every moment seen by 2+ cameras each corner is triangulated (N-view DLT,
//    common/geometry/triangulation.h) and the known board is fitted to them rigidly; the
//    residuals (mm) measure the whole chain (intrinsics, distortion, relative poses). They come
//    from the calibration images themselves, so they are a consistency figure, not an
//    independent test.
//
// Units: pixels for image quantities, metres for poses, millimetres for the accuracy.
// Failure: an Error naming the camera (fewer views than needed, a camera that shares no moment
// with the others, a solver failure). Threading: pure function; Ceres uses `threads` threads.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "calib/board.h"
#include "calib/intrinsic.h"
#include "calib/views.h"
#include "common/camera/camera_io.h"
#include "common/util/status.h"

namespace mocap::calib {

struct RigCameraInput {
  std::string name;
  cv::Size image_size;
  std::vector<std::optional<BoardView>> views;  // one per moment; nullopt: board not seen
};

struct RigOptions {
  enum class World { kBoard, kCamera0 };
  World world = World::kBoard;
  double huber_px = 1.0;
  int max_iterations = 200;
  int threads = 2;
  IntrinsicOptions intrinsic;
};

struct RigCameraResult {
  NamedCamera camera;
  double initial_rms_px = 0;  // its own calibrateCamera
  double rms_px = 0;          // after bundle adjustment (plain RMS, no robust loss)
  std::vector<double> view_rms_px;  // one per moment; NaN where the board was not seen
};

struct RigAccuracy {
  int moments = 0;  // moments seen by 2+ cameras
  int points = 0;   // triangulated corners
  double rms_mm = 0;
  double max_mm = 0;
};

struct RigResult {
  std::vector<RigCameraResult> cameras;
  std::vector<std::optional<Eigen::Isometry3d>> world_from_board;  // per moment
  double rms_px = 0;  // all corners of all cameras
  RigAccuracy accuracy;
  int world_moment = 0;  // the moment that defines the world with World::kBoard
  // The view with the largest RMS, for the report.
  int worst_camera = 0, worst_moment = 0;
  std::vector<cv::Point2f> worst_detected_px, worst_reprojected_px;
};

StatusOr<RigResult> CalibrateRig(const std::vector<RigCameraInput>& cameras,
                                 const BoardSpec& board, const RigOptions& options = {});

// Rigid fit of the board to triangulated corners at each moment seen by 2+ cameras.
RigAccuracy MeasureRigAccuracy(const std::vector<RigCameraInput>& inputs,
                               const std::vector<Camera>& cameras, const BoardSpec& board);

}  // namespace mocap::calib
