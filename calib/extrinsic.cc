#include "calib/extrinsic.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "calib/intrinsic.h"

namespace mocap::calib {

std::vector<cv::Point3d> BoardCornersInWorld(const BoardSpec& board) {
  std::vector<cv::Point3d> out;
  const cv::Matx33d world_from_board = WorldFromBoardRotation();
  for (int r = 0; r < board.rows; ++r)
    for (int c = 0; c < board.cols; ++c)
      out.push_back(world_from_board * cv::Point3d(c * board.square_m, r * board.square_m, 0));
  return out;
}

StatusOr<ExtrinsicResult> EstimateExtrinsic(const Camera& camera,
                                            const std::vector<cv::Point2f>& corners_px,
                                            const BoardSpec& board) {
  if (static_cast<int>(corners_px.size()) != board.CornerCount())
    return Error{"expected " + std::to_string(board.CornerCount()) + " corners"};
  const Camera in_metres = camera.InUnits(LengthUnit::kMetre);
  const cv::Mat k = CameraMatrixOf(in_metres), dist = DistortionOf(in_metres);
  const std::vector<cv::Point3d> object = BoardCornersInWorld(board);
  cv::Vec3d rvec, tvec;
  bool ok = false;
  try {
    ok = cv::solvePnP(object, corners_px, k, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception& e) {
    return Error{"pose estimation failed: " + e.err};
  }
  if (!ok) return Error{"pose estimation failed"};
  ExtrinsicResult result;
  result.camera = in_metres;
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) result.camera.rotation_cam_from_world(i, j) = r(i, j);
    result.camera.translation_cam_from_world[i] = tvec[i];
  }
  if (tvec[2] <= 0) return Error{"pose estimation failed: the board comes out behind the camera"};
  std::vector<cv::Point2d> reprojected;
  cv::projectPoints(object, rvec, tvec, k, dist, reprojected);
  for (const cv::Point2d& p : reprojected) result.reprojected_px.emplace_back(p);
  result.rms_px = ViewRmsPx(corners_px, result.reprojected_px);
  return result;
}

}  // namespace mocap::calib
