// A synthetic face for the mocap-face tests: coloured discs (distinct hues) on a skin-coloured
// frame, on a head that translates, rotates and scales about the image centre, some discs also
// moving by themselves (the "expression"). Truth in image pixels (x right, y down).
#pragma once

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace mocap::testing {

struct FaceSceneMarker {
  std::string name;
  cv::Point2d in_head;  // head frame: px from the head centre, x right, y down
  int hue;              // OpenCV hue 0..179
  cv::Point2d expression_amplitude_px{0, 0};  // added in the head frame: amplitude * sin
};

struct FaceScene {
  int width = 640, height = 480, radius_px = 10;
  double rotation_amplitude_rad = 0.15, translation_amplitude_px = 20, scale_amplitude = 0.05;
  int period_frames = 60;
  std::vector<FaceSceneMarker> markers = {
      {"nose", {0, 0}, 60},
      {"rigid_forehead", {0, -120}, 120},
      {"rigid_left_temple", {-130, -60}, 90},
      {"rigid_right_temple", {130, -60}, 150},
      {"chin", {0, 130}, 30, {0, 12}},
      {"mouth_left", {-60, 70}, 105, {-8, -4}},
      {"mouth_right", {60, 70}, 75, {8, -4}},
  };

  double Phase(int frame) const { return std::sin(2 * M_PI * frame / period_frames); }

  // Head frame -> image at `frame` (identity at frame 0 up to the centre offset).
  cv::Point2d HeadToImage(int frame, cv::Point2d p) const {
    const double s = 1 + scale_amplitude * Phase(frame);
    const double a = rotation_amplitude_rad * Phase(frame);
    const double c = std::cos(2 * M_PI * frame / period_frames);
    const cv::Point2d t(translation_amplitude_px * Phase(frame),
                        0.5 * translation_amplitude_px * (1 - c));
    return {width / 2.0 + t.x + s * (std::cos(a) * p.x - std::sin(a) * p.y),
            height / 2.0 + t.y + s * (std::sin(a) * p.x + std::cos(a) * p.y)};
  }
  // The marker in the head frame, expression included.
  cv::Point2d InHead(int frame, int m) const {
    return markers[m].in_head + markers[m].expression_amplitude_px * Phase(frame);
  }
  cv::Point2d Truth(int frame, int m) const { return HeadToImage(frame, InHead(frame, m)); }

  static cv::Scalar Bgr(int hue) {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 255, 230)), bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    const cv::Vec3b v = bgr.at<cv::Vec3b>(0, 0);
    return {double(v[0]), double(v[1]), double(v[2])};
  }

  cv::Mat Render(int frame) const {
    cv::Mat image(height, width, CV_8UC3, cv::Scalar(140, 170, 220));  // skin (BGR)
    for (int m = 0; m < static_cast<int>(markers.size()); ++m) {
      const cv::Point2d p = Truth(frame, m);
      cv::circle(image, cv::Point(cvRound(p.x * 16), cvRound(p.y * 16)), radius_px * 16,
                 Bgr(markers[m].hue), cv::FILLED, cv::LINE_AA, 4);
    }
    return image;
  }

  std::string MarkersYaml() const {
    std::string yaml = "%YAML:1.0\nmarkers:\n";
    for (int m = 0; m < static_cast<int>(markers.size()); ++m) {
      const cv::Point2d p = Truth(0, m);
      yaml += "  - {name: " + markers[m].name + ", x: " + std::to_string(p.x) +
              ", y: " + std::to_string(p.y) + "}\n";
    }
    return yaml;
  }
};

}  // namespace mocap::testing
