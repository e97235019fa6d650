#include "calib/coverage.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mocap::calib {

double Coverage::Fraction() const {
  if (covered.empty()) return 0;
  return static_cast<double>(std::count(covered.begin(), covered.end(), true)) / covered.size();
}

Coverage ComputeCoverage(const std::vector<BoardView>& views, cv::Size image_size, int grid_cols,
                         int grid_rows) {
  Coverage c;
  c.grid_cols = grid_cols;
  c.grid_rows = grid_rows;
  c.covered.assign(static_cast<size_t>(grid_cols) * grid_rows, false);
  for (const BoardView& v : views) {
    for (const cv::Point2f& p : v.corners_px) {
      const int gx = static_cast<int>(std::floor((p.x + 0.5f) * grid_cols / image_size.width));
      const int gy = static_cast<int>(std::floor((p.y + 0.5f) * grid_rows / image_size.height));
      if (gx < 0 || gy < 0 || gx >= grid_cols || gy >= grid_rows) continue;
      c.covered[static_cast<size_t>(gy) * grid_cols + gx] = true;
    }
  }
  return c;
}

void DrawCoverage(const Coverage& coverage, cv::Mat* bgr) {
  cv::Mat tint = bgr->clone();
  for (int gy = 0; gy < coverage.grid_rows; ++gy) {
    for (int gx = 0; gx < coverage.grid_cols; ++gx) {
      if (coverage.covered[static_cast<size_t>(gy) * coverage.grid_cols + gx]) continue;
      const cv::Rect cell(gx * bgr->cols / coverage.grid_cols, gy * bgr->rows / coverage.grid_rows,
                          bgr->cols / coverage.grid_cols, bgr->rows / coverage.grid_rows);
      cv::rectangle(tint, cell, cv::Scalar(0, 0, 255), cv::FILLED);
    }
  }
  cv::addWeighted(tint, 0.25, *bgr, 0.75, 0, *bgr);
}

}  // namespace mocap::calib
