#include "server/render/text_overlay.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mocap {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Premultiplied: the colour scaled by its alpha.
cv::Scalar Premultiplied(Rgba c) {
  const double a = c.a / 255.0;
  return cv::Scalar(c.r * a, c.g * a, c.b * a, c.a);
}

}  // namespace

void TextOverlay::Reset(int width_px, int height_px, double ui_scale) {
  if (image_.cols != width_px || image_.rows != height_px) {
    image_.create(height_px, width_px, CV_8UC4);
  }
  image_.setTo(cv::Scalar::all(0));
  ui_scale_ = ui_scale;
}

void TextOverlay::Text(const Eigen::Vector2d& origin_px, const std::string& text, Rgba colour,
                       double size) {
  const cv::Point origin(static_cast<int>(std::lround(origin_px.x())),
                         static_cast<int>(std::lround(origin_px.y())));
  const double scale = FontScale(size);
  const int thickness = std::max(1, static_cast<int>(std::lround(1.2 * ui_scale_ * size)));
  cv::putText(image_, text, origin, kFont, scale, Premultiplied({0, 0, 0, 220}), thickness + 2,
              cv::LINE_AA);
  cv::putText(image_, text, origin, kFont, scale, Premultiplied(colour), thickness, cv::LINE_AA);
}

void TextOverlay::Panel(const Eigen::Vector2d& corner_px, const std::vector<std::string>& lines,
                        Rgba colour, double size) {
  const double scale = FontScale(size);
  int baseline = 0;
  const int line_h =
      static_cast<int>(cv::getTextSize("Mg", kFont, scale, 1, &baseline).height * 1.8) + 2;
  int width = 0;
  for (const std::string& line : lines) {
    width = std::max(width, cv::getTextSize(line, kFont, scale, 1, &baseline).width);
  }
  const int pad = static_cast<int>(10 * ui_scale_);
  const cv::Point tl(static_cast<int>(corner_px.x()), static_cast<int>(corner_px.y()));
  const cv::Rect box(tl, cv::Size(width + 2 * pad, line_h * static_cast<int>(lines.size()) + pad));
  cv::Mat roi = image_(box & cv::Rect(0, 0, image_.cols, image_.rows));
  roi.setTo(Premultiplied({12, 14, 20, 200}));
  for (size_t i = 0; i < lines.size(); ++i) {
    Text(Eigen::Vector2d(tl.x + pad, tl.y + pad / 2 + line_h * (i + 0.75)), lines[i], colour,
         size);
  }
}

void TextOverlay::TopBar(const std::string& text, Rgba colour) {
  const double scale = FontScale(1.0);
  int baseline = 0;
  const int text_h = cv::getTextSize(text, kFont, scale, 1, &baseline).height;
  const int bar_h = std::min(image_.rows, text_h * 2 + 6);
  image_(cv::Rect(0, 0, image_.cols, bar_h)).setTo(Premultiplied({10, 12, 16, 190}));
  Text(Eigen::Vector2d(8 * ui_scale_, 0.5 * bar_h + 0.5 * text_h), text, colour);
}

}  // namespace mocap
