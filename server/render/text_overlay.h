// Text and translucent panels for the renderer, rasterized on the CPU with cv::putText (Hershey
// fonts, anti-aliased) into a premultiplied-alpha RGBA image that the GL code draws as one
// texture over the scene. This avoids a hand-written font and any font-file dependency.
//
// Units: pixels of the viewport, origin top-left, y down. Colours are RGBA (0..255).
// Threading: bound to one thread.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace mocap {

struct Rgba {
  uint8_t r = 255, g = 255, b = 255, a = 255;
};

class TextOverlay {
 public:
  // Clears to fully transparent at the given size; `ui_scale` scales every font (1: 720 rows).
  void Reset(int width_px, int height_px, double ui_scale);
  // Text whose baseline starts at `origin_px`, with a dark outline so it reads on any background.
  void Text(const Eigen::Vector2d& origin_px, const std::string& text, Rgba colour,
            double size = 1.0);
  // A translucent dark panel holding `lines`, top-left at `corner_px`.
  void Panel(const Eigen::Vector2d& corner_px, const std::vector<std::string>& lines,
             Rgba colour, double size = 1.0);
  // A translucent bar across the top with one line of text.
  void TopBar(const std::string& text, Rgba colour);
  int width() const { return image_.cols; }
  int height() const { return image_.rows; }
  // Premultiplied RGBA, row 0 at the top.
  const cv::Mat& rgba() const { return image_; }

 private:
  double FontScale(double size) const { return 0.5 * ui_scale_ * size; }
  cv::Mat image_;
  double ui_scale_ = 1;
};

}  // namespace mocap
