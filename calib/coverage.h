// Which parts of the image the board has covered so far (the `live` overlay): the image is
// cut into grid_cols x grid_rows cells; a cell is covered when a board corner of any view fell
// in it. Pixels as in common/camera/camera.h. Threading: pure functions.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "calib/views.h"

namespace mocap::calib {

struct Coverage {
  int grid_cols = 8, grid_rows = 6;
  std::vector<bool> covered;  // row-major, grid_cols * grid_rows
  double Fraction() const;
};

Coverage ComputeCoverage(const std::vector<BoardView>& views, cv::Size image_size,
                         int grid_cols = 8, int grid_rows = 6);
// Tints uncovered cells red on a BGR image of `image_size`.
void DrawCoverage(const Coverage& coverage, cv::Mat* bgr);

}  // namespace mocap::calib
