#include "calib/intrinsic.h"

#include <cmath>
#include <opencv2/calib3d.hpp>

namespace mocap::calib {

cv::Mat CameraMatrixOf(const Camera& camera) {
  const Intrinsics& in = camera.intrinsics;
  return (cv::Mat_<double>(3, 3) << in.fx, in.skew, in.cx, 0, in.fy, in.cy, 0, 0, 1);
}

cv::Mat DistortionOf(const Camera& camera) {
  const Distortion& d = camera.distortion;
  return (cv::Mat_<double>(5, 1) << d.k1, d.k2, d.p1, d.p2, d.k3);
}

double ViewRmsPx(const std::vector<cv::Point2f>& detected,
                 const std::vector<cv::Point2f>& reprojected) {
  double sum = 0;
  for (size_t i = 0; i < detected.size(); ++i) {
    const cv::Point2f d = detected[i] - reprojected[i];
    sum += d.dot(d);
  }
  return detected.empty() ? 0 : std::sqrt(sum / static_cast<double>(detected.size()));
}

StatusOr<IntrinsicResult> CalibrateIntrinsics(const std::vector<BoardView>& views,
                                              const BoardSpec& board, cv::Size image_size,
                                              const IntrinsicOptions& options) {
  if (static_cast<int>(views.size()) < options.min_views) {
    return Error{"only " + std::to_string(views.size()) + " usable view(s) of the board, need at least " +
                 std::to_string(options.min_views)};
  }
  const std::vector<cv::Point3f> object = BoardObjectPoints(board);
  std::vector<std::vector<cv::Point3f>> object_points(views.size(), object);
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const BoardView& v : views) image_points.push_back(v.corners_px);
  cv::Mat k, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  IntrinsicResult result;
  try {
    result.rms_px = cv::calibrateCamera(object_points, image_points, image_size, k, dist, rvecs,
                                        tvecs, 0,
                                        cv::TermCriteria(cv::TermCriteria::COUNT +
                                                             cv::TermCriteria::EPS,
                                                         100, 1e-12));
  } catch (const cv::Exception& e) {
    return Error{"calibration failed: " + e.err};
  }
  Camera& cam = result.camera;
  cam.image_width = image_size.width;
  cam.image_height = image_size.height;
  cam.intrinsics = {k.at<double>(0, 0), k.at<double>(1, 1), k.at<double>(0, 2),
                    k.at<double>(1, 2), k.at<double>(0, 1)};
  cam.distortion = {dist.at<double>(0), dist.at<double>(1), dist.at<double>(2),
                    dist.at<double>(3), dist.at<double>(4)};
  cam.rms_px = result.rms_px;
  if (!std::isfinite(result.rms_px) || !(cam.intrinsics.fx > 0) || !(cam.intrinsics.fy > 0))
    return Error{"calibration failed: the solution is degenerate (vary the board's tilt)"};
  for (size_t i = 0; i < views.size(); ++i) {
    ViewResult v;
    v.name = views[i].name;
    v.rvec_cam_from_board = cv::Vec3d(rvecs[i]);
    v.t_cam_from_board_m = cv::Vec3d(tvecs[i]);
    v.detected_px = views[i].corners_px;
    cv::projectPoints(object, rvecs[i], tvecs[i], k, dist, v.reprojected_px);
    v.rms_px = ViewRmsPx(v.detected_px, v.reprojected_px);
    result.views.push_back(std::move(v));
  }
  return result;
}

}  // namespace mocap::calib
