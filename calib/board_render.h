// Renders chessboard images through a distorted camera, for accuracy tests with known truth.
//
// The board: (cols+1) x (rows+1) squares around the inner corners of calib/board.h, the square
// diagonally before corner 0 black, inside a white margin one square wide; the background is
// mid grey. Each pixel is the mean of supersample x supersample point samples, each sample's
// ray found by inverting the lens model (so perspective and distortion are exact per sample),
// then a Gaussian blur of `blur_sigma_px` (lens blur), seeded Gaussian noise and 8-bit
// quantisation.
// Frames: world_from_board (metres) places the board; the camera's cam_from_world as usual.
// Threading: a BoardRenderer is bound to one thread (it caches the camera's ray map).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>

#include "calib/board.h"
#include "common/camera/camera.h"

namespace mocap::calib {

struct RenderOptions {
  int supersample = 4;
  double blur_sigma_px = 0.6;
  double noise_sigma_grey = 1.0;  // grey levels (0..255)
  uint64_t seed = 1;
};

class BoardRenderer {
 public:
  BoardRenderer(const Camera& camera, const RenderOptions& options);
  // 8-bit grey image of the board at `world_from_board`.
  cv::Mat Render(const BoardSpec& board, const Eigen::Isometry3d& world_from_board,
                 uint64_t seed) const;

 private:
  // Pixels that can show the board or its margin (the rest is background).
  cv::Rect BoardBoundsPx(const BoardSpec& board, const Eigen::Isometry3d& world_from_board) const;

  Camera camera_;
  RenderOptions options_;
  cv::Mat normalized_;  // CV_32FC2, (height*ss) x (width*ss): undistorted ray of each sample
};

}  // namespace mocap::calib
