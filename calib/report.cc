#include "calib/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/util/atomic_file.h"

namespace mocap::calib {
namespace {

const cv::Scalar kBlack(0, 0, 0), kRed(0, 0, 220), kGreen(0, 170, 0), kBlue(200, 80, 0),
    kGrey(150, 150, 150), kWhite(255, 255, 255);

void Text(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.45,
          cv::Scalar colour = kBlack) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

std::string Fixed(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace

cv::Mat DrawErrorBars(const ErrorBars& bars, int width) {
  const int height = 260, left = 50, bottom = 60, top = 30;
  cv::Mat img(height, width, CV_8UC3, kWhite);
  Text(img, bars.title, {10, 20}, 0.5);
  const size_t n = bars.rms_px.size();
  if (n == 0) return img;
  const double max_rms = std::max(1e-6, *std::max_element(bars.rms_px.begin(), bars.rms_px.end()));
  const size_t worst = std::max_element(bars.rms_px.begin(), bars.rms_px.end()) - bars.rms_px.begin();
  const int plot_h = height - bottom - top;
  const double slot = static_cast<double>(width - left - 10) / n;
  cv::line(img, {left, height - bottom}, {width - 10, height - bottom}, kBlack);
  Text(img, Fixed(max_rms, 3) + " px", {2, top + 4}, 0.35);
  Text(img, "0", {left - 12, height - bottom}, 0.35);
  for (size_t i = 0; i < n; ++i) {
    const int x0 = left + static_cast<int>(i * slot + 0.15 * slot);
    const int x1 = left + static_cast<int>((i + 1) * slot - 0.15 * slot);
    const int h = static_cast<int>(plot_h * bars.rms_px[i] / max_rms);
    cv::rectangle(img, {x0, height - bottom - h}, {std::max(x0 + 1, x1), height - bottom},
                  i == worst ? kRed : kBlue, cv::FILLED);
    if (i < bars.labels.size()) {
      cv::Mat label(14, bottom - 4, CV_8UC3, kWhite);
      Text(label, bars.labels[i], {0, 11}, 0.33);
      cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
      const int lx = std::clamp((x0 + x1) / 2 - 7, 0, width - label.cols);
      label.copyTo(img(cv::Rect(lx, height - bottom + 3, label.cols, label.rows)));
    }
  }
  return img;
}

cv::Mat DrawWorstView(const WorstView& view, int width) {
  cv::Mat canvas;
  if (view.image.empty()) {
    canvas = cv::Mat(view.image_size, CV_8UC3, kWhite);
  } else if (view.image.channels() == 1) {
    cv::cvtColor(view.image, canvas, cv::COLOR_GRAY2BGR);
  } else {
    canvas = view.image.clone();
  }
  for (size_t i = 0; i < view.detected_px.size(); ++i) {
    const cv::Point2f d = view.detected_px[i];
    cv::circle(canvas, d, 4, kGreen, 1, cv::LINE_AA);
    if (i < view.reprojected_px.size()) {
      const cv::Point2f r = view.reprojected_px[i];
      cv::drawMarker(canvas, r, kRed, cv::MARKER_CROSS, 6, 1, cv::LINE_AA);
      cv::line(canvas, d, d + (r - d) * view.residual_gain, kRed, 1, cv::LINE_AA);
    }
  }
  const double scale = static_cast<double>(width) / canvas.cols;
  cv::resize(canvas, canvas, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat out(canvas.rows + 28, width, CV_8UC3, kWhite);
  canvas.copyTo(out(cv::Rect(0, 28, canvas.cols, canvas.rows)));
  Text(out, view.title + "  (green: detected, red: reprojected, residual x" +
                Fixed(view.residual_gain, 0) + ")",
       {10, 19}, 0.45);
  return out;
}

cv::Mat DrawRigTopView(const std::vector<NamedCamera>& cameras,
                       const std::vector<cv::Point3d>& points_in_world_m, int width) {
  cv::Mat img(width, width, CV_8UC3, kWhite);
  Text(img, "top view (world X right, Y up, metres)", {10, 20}, 0.5);
  std::vector<Eigen::Vector3d> centres;
  double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
  auto grow = [&](double x, double y) {
    lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
  };
  for (const NamedCamera& nc : cameras) {
    centres.push_back(nc.camera.InUnits(LengthUnit::kMetre).CenterInWorld());
    grow(centres.back().x(), centres.back().y());
  }
  for (const cv::Point3d& p : points_in_world_m) grow(p.x, p.y);
  if (centres.empty() && points_in_world_m.empty()) return img;
  const double span = std::max({hi_x - lo_x, hi_y - lo_y, 0.1}) * 1.25;
  const double cx = 0.5 * (lo_x + hi_x), cy = 0.5 * (lo_y + hi_y);
  const double px_per_m = (width - 60) / span;
  auto to_px = [&](double x, double y) {
    return cv::Point(static_cast<int>(width / 2 + (x - cx) * px_per_m),
                     static_cast<int>(width / 2 + 15 - (y - cy) * px_per_m));
  };
  const double grid_m = std::pow(10.0, std::floor(std::log10(span / 2)));
  for (double g = std::floor((cx - span) / grid_m) * grid_m; g < cx + span; g += grid_m) {
    cv::line(img, to_px(g, cy - span), to_px(g, cy + span), cv::Scalar(235, 235, 235));
    cv::line(img, to_px(cx - span, g), to_px(cx + span, g), cv::Scalar(235, 235, 235));
  }
  Text(img, "grid " + Fixed(grid_m, grid_m < 1 ? 2 : 0) + " m", {10, width - 10}, 0.4, kGrey);
  for (const cv::Point3d& p : points_in_world_m) cv::circle(img, to_px(p.x, p.y), 1, kGrey, cv::FILLED);
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Eigen::Vector3d axis = cameras[i].camera.rotation_cam_from_world.row(2).transpose();
    const cv::Point c = to_px(centres[i].x(), centres[i].y());
    const Eigen::Vector3d tip = centres[i] + axis * (0.08 * span);
    cv::arrowedLine(img, c, to_px(tip.x(), tip.y()), kBlue, 1, cv::LINE_AA);
    cv::circle(img, c, 4, kRed, cv::FILLED, cv::LINE_AA);
    Text(img, cameras[i].name, c + cv::Point(6, -6), 0.4);
  }
  return img;
}

Status WritePanelsPng(const std::string& path, const std::vector<cv::Mat>& panels) {
  int width = 0, height = 0;
  for (const cv::Mat& p : panels) width = std::max(width, p.cols), height += p.rows;
  if (width == 0) return Error{path + ": nothing to draw"};
  cv::Mat out(height, width, CV_8UC3, kWhite);
  int y = 0;
  for (const cv::Mat& p : panels) {
    p.copyTo(out(cv::Rect(0, y, p.cols, p.rows)));
    y += p.rows;
  }
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(".png", out, bytes)) return Error{path + ": cannot encode PNG"};
  } catch (const cv::Exception& e) {
    return Error{path + ": cannot encode PNG: " + e.err};
  }
  return WriteFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

Status WriteRigTopViewPng(const std::string& path, const std::vector<NamedCamera>& cameras,
                          const std::vector<cv::Point3d>& points_in_world_m) {
  return WritePanelsPng(path, {DrawRigTopView(cameras, points_in_world_m, 640)});
}

}  // namespace mocap::calib
