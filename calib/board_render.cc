#include "calib/board_render.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mocap::calib {
namespace {

constexpr float kBackground = 110.f;

// Grey level of the board texture at board-plane point (u, v) in metres.
float BoardValue(const BoardSpec& board, double u, double v) {
  const double s = board.square_m;
  const double i = std::floor(u / s) + 1, j = std::floor(v / s) + 1;  // square index, 0-based
  const bool on_squares = i >= 0 && j >= 0 && i <= board.cols && j <= board.rows;
  if (on_squares) return (static_cast<long>(i + j) % 2 == 0) ? 20.f : 235.f;
  const bool on_margin = i >= -1 && j >= -1 && i <= board.cols + 1 && j <= board.rows + 1;
  return on_margin ? 235.f : kBackground;
}

}  // namespace

BoardRenderer::BoardRenderer(const Camera& camera, const RenderOptions& options)
    : camera_(camera.InUnits(LengthUnit::kMetre)), options_(options) {
  const int ss = options_.supersample;
  const int rows = camera_.image_height * ss, cols = camera_.image_width * ss;
  // Exact rays on a grid of one node per `ss` samples, bilinear in between (the lens model is
  // smooth: the interpolation error is far below 1e-4 px).
  const int grid_rows = (rows - 1) / ss + 2, grid_cols = (cols - 1) / ss + 2;
  cv::Mat grid(grid_rows, grid_cols, CV_64FC2);
  for (int gy = 0; gy < grid_rows; ++gy) {
    for (int gx = 0; gx < grid_cols; ++gx) {
      // Sample centres: pixel p covers [p - 0.5, p + 0.5].
      const Eigen::Vector2d pixel((gx * ss + 0.5) / ss - 0.5, (gy * ss + 0.5) / ss - 0.5);
      const auto n = camera_.NormalizedFromPixel(pixel);
      grid.at<cv::Vec2d>(gy, gx) = n ? cv::Vec2d(n->x(), n->y()) : cv::Vec2d(NAN, NAN);
    }
  }
  normalized_.create(rows, cols, CV_32FC2);
  for (int y = 0; y < rows; ++y) {
    const int gy = y / ss;
    const double fy = static_cast<double>(y % ss) / ss;
    for (int x = 0; x < cols; ++x) {
      const int gx = x / ss;
      const double fx = static_cast<double>(x % ss) / ss;
      const cv::Vec2d v = (1 - fy) * ((1 - fx) * grid.at<cv::Vec2d>(gy, gx) + fx * grid.at<cv::Vec2d>(gy, gx + 1)) +
                          fy * ((1 - fx) * grid.at<cv::Vec2d>(gy + 1, gx) + fx * grid.at<cv::Vec2d>(gy + 1, gx + 1));
      normalized_.at<cv::Vec2f>(y, x) = cv::Vec2f(static_cast<float>(v[0]), static_cast<float>(v[1]));
    }
  }
}

cv::Rect BoardRenderer::BoardBoundsPx(const BoardSpec& board,
                                     const Eigen::Isometry3d& world_from_board) const {
  const cv::Rect full(0, 0, camera_.image_width, camera_.image_height);
  const double s = board.square_m;
  const double u0 = -2 * s, v0 = -2 * s, u1 = (board.cols + 1) * s, v1 = (board.rows + 1) * s;
  double lo_x = 1e300, lo_y = 1e300, hi_x = -1e300, hi_y = -1e300;
  constexpr int kSteps = 64;
  for (int i = 0; i <= kSteps; ++i) {
    const double a = static_cast<double>(i) / kSteps;
    for (const Eigen::Vector2d& uv : {Eigen::Vector2d(u0 + a * (u1 - u0), v0), Eigen::Vector2d(u0 + a * (u1 - u0), v1),
                                      Eigen::Vector2d(u0, v0 + a * (v1 - v0)), Eigen::Vector2d(u1, v0 + a * (v1 - v0))}) {
      const auto pixel = camera_.ProjectToPixel(world_from_board * Eigen::Vector3d(uv.x(), uv.y(), 0));
      if (!pixel) return full;
      lo_x = std::min(lo_x, pixel->x()), hi_x = std::max(hi_x, pixel->x());
      lo_y = std::min(lo_y, pixel->y()), hi_y = std::max(hi_y, pixel->y());
    }
  }
  const cv::Rect box(static_cast<int>(std::floor(lo_x)) - 2, static_cast<int>(std::floor(lo_y)) - 2,
                     static_cast<int>(hi_x - lo_x) + 6, static_cast<int>(hi_y - lo_y) + 6);
  return box & full;
}

cv::Mat BoardRenderer::Render(const BoardSpec& board, const Eigen::Isometry3d& world_from_board,
                              uint64_t seed) const {
  const Eigen::Isometry3d cam_from_board =
      Eigen::Translation3d(camera_.translation_cam_from_world) *
      Eigen::Isometry3d(camera_.rotation_cam_from_world) * world_from_board;
  // normalized ~ H [u v 1]^T with H = [r1 r2 t]; board plane from ray: H^-1.
  Eigen::Matrix3d h;
  h.col(0) = cam_from_board.linear().col(0);
  h.col(1) = cam_from_board.linear().col(1);
  h.col(2) = cam_from_board.translation();
  const Eigen::Matrix3d board_from_ray = h.inverse();
  const Eigen::Matrix3f m = board_from_ray.cast<float>();
  const int ss = options_.supersample;
  const cv::Rect roi = BoardBoundsPx(board, world_from_board);
  cv::Mat samples(normalized_.size(), CV_32F, cv::Scalar(kBackground));
  for (int y = roi.y * ss; y < (roi.y + roi.height) * ss; ++y) {
    const cv::Vec2f* ray = normalized_.ptr<cv::Vec2f>(y);
    float* out = samples.ptr<float>(y);
    for (int x = roi.x * ss; x < (roi.x + roi.width) * ss; ++x) {
      const float rx = ray[x][0], ry = ray[x][1];
      const float qx = m(0, 0) * rx + m(0, 1) * ry + m(0, 2);
      const float qy = m(1, 0) * rx + m(1, 1) * ry + m(1, 2);
      const float qz = m(2, 0) * rx + m(2, 1) * ry + m(2, 2);
      // qz <= 0: the ray meets the board's plane behind the camera (or never).
      out[x] = (qz > 0) ? BoardValue(board, qx / qz, qy / qz) : kBackground;
    }
  }
  cv::Mat image;
  cv::resize(samples, image, cv::Size(camera_.image_width, camera_.image_height), 0, 0,
             cv::INTER_AREA);
  if (options_.blur_sigma_px > 0)
    cv::GaussianBlur(image, image, cv::Size(0, 0), options_.blur_sigma_px);
  if (options_.noise_sigma_grey > 0) {
    cv::Mat noise(image.size(), CV_32F);
    cv::RNG rng(seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options_.noise_sigma_grey);
    image += noise;
  }
  cv::Mat grey;
  image.convertTo(grey, CV_8U);  // rounds and saturates
  return grey;
}

}  // namespace mocap::calib
