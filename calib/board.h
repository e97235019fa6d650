// The chessboard target and its detection in images.
//
// Board frame: origin at the first inner corner (the first corner OpenCV reports), X along the
// board's columns, Y along its rows, Z = X x Y (into the board when seen from the printed side,
// OpenCV's convention); lengths in metres. Inner corners are numbered row by row: corner
// i = r * cols + c sits at (c * square_m, r * square_m, 0).
// Pixels follow common/camera/camera.h (origin at the centre of the top-left pixel).
//
// Failure: parsers return an Error naming the text; detection returns std::nullopt when the
// board is not found. Threading: pure functions, safe to call from any thread.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/util/status.h"

namespace mocap::calib {

struct BoardSpec {
  int cols = 9;            // inner corners along a row
  int rows = 6;            // inner corners along a column
  double square_m = 0.025;  // side of a square, metres
  int CornerCount() const { return cols * rows; }
};

// "9x6" -> {9, 6}; both at least 2, at most 100.
StatusOr<cv::Size> ParseBoardSize(const std::string& text);
// "640x480" -> {640, 480}; both 1..100000.
StatusOr<cv::Size> ParseImageSize(const std::string& text);
// Board corners in the board frame (metres), in detection order.
std::vector<cv::Point3f> BoardObjectPoints(const BoardSpec& board);

enum class CornerDetector { kClassic, kSectorBased };

struct DetectionOptions {
  CornerDetector detector = CornerDetector::kClassic;
  // The cornerSubPix half-window is this fraction of the smallest distance between neighbouring
  // corners, clamped to [min_half_window_px, max_half_window_px].
  double half_window_fraction = 0.6;
  int min_half_window_px = 2;
  int max_half_window_px = 11;
};

struct BoardDetection {
  std::vector<cv::Point2f> corners_px;  // CornerCount() corners, board order
  int half_window_px = 0;               // the sub-pixel window actually used
};

// Smallest distance (px) between horizontally or vertically neighbouring corners.
double MinNeighbourDistancePx(const std::vector<cv::Point2f>& corners, const BoardSpec& board);
// The cornerSubPix half-window for corners this far apart.
int SubPixHalfWindow(double min_neighbour_distance_px, const DetectionOptions& options);

// Finds the board in an 8-bit grey or BGR image and refines the corners to sub-pixel accuracy.
std::optional<BoardDetection> DetectBoard(const cv::Mat& image, const BoardSpec& board,
                                          const DetectionOptions& options = {});

}  // namespace mocap::calib

namespace mocap::calib {

// The world frame a board defines (`extrinsic`, and `rig` with --world board): origin at the
// first inner corner, X along the board's columns, Y against its rows, Z out of the printed face
// (towards a camera that sees it; up when the board lies face up on the floor).
// point_in_world = WorldFromBoardRotation() * point_in_board (a rotation of 180 degrees about X).
inline cv::Matx33d WorldFromBoardRotation() { return cv::Matx33d(1, 0, 0, 0, -1, 0, 0, 0, -1); }

}  // namespace mocap::calib
