// The `--report FILE.png` pictures: panels drawn with OpenCV and stacked vertically.
// - error bars: one bar per view, its reprojection RMS (px), the worst view in red;
// - worst view: the image (grey) with detected corners (green circles) and reprojected corners
//   (red crosses), the residuals magnified by `residual_gain` as red lines;
// - rig top view: camera centres projected on the world XY plane (metres), each with its
//   viewing direction, name and optional extra points (e.g. board corners).
// Failure: an Error naming the file when it cannot be encoded or written (written atomically).
// Threading: pure functions.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/camera/camera_io.h"
#include "common/util/status.h"

namespace mocap::calib {

struct ErrorBars {
  std::string title;
  std::vector<std::string> labels;
  std::vector<double> rms_px;
};

struct WorstView {
  std::string title;
  cv::Mat image;  // may be empty: a blank canvas of `image_size` is used
  cv::Size image_size;
  std::vector<cv::Point2f> detected_px;
  std::vector<cv::Point2f> reprojected_px;
  double residual_gain = 20;
};

cv::Mat DrawErrorBars(const ErrorBars& bars, int width);
cv::Mat DrawWorstView(const WorstView& view, int width);
cv::Mat DrawRigTopView(const std::vector<NamedCamera>& cameras,
                       const std::vector<cv::Point3d>& points_in_world_m, int width);

// Stacks the panels (any widths) vertically on a white background and writes a PNG.
Status WritePanelsPng(const std::string& path, const std::vector<cv::Mat>& panels);
Status WriteRigTopViewPng(const std::string& path, const std::vector<NamedCamera>& cameras,
                          const std::vector<cv::Point3d>& points_in_world_m);

}  // namespace mocap::calib
