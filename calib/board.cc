#include "calib/board.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace mocap::calib {
namespace {

StatusOr<cv::Size> ParsePair(const std::string& text, int min_value, int max_value,
                             const std::string& what) {
  std::istringstream in(text);
  long a = 0, b = 0;
  char x = 0;
  std::string rest;
  if (!(in >> a >> x >> b) || (x != 'x' && x != 'X') || (in >> rest)) {
    return Error{"bad " + what + " '" + text + "': expected WxH, e.g. " +
                 (what == "board size" ? "9x6" : "640x480")};
  }
  if (a < min_value || b < min_value || a > max_value || b > max_value) {
    return Error{"bad " + what + " '" + text + "': each number must be in " +
                 std::to_string(min_value) + ".." + std::to_string(max_value)};
  }
  return cv::Size(static_cast<int>(a), static_cast<int>(b));
}

// Mean grey level in a small disc at `at` (clipped to the image).
double MeanAround(const cv::Mat& grey, cv::Point2f at, double radius) {
  const int r = std::max(1, static_cast<int>(radius));
  const cv::Rect box = cv::Rect(static_cast<int>(at.x) - r, static_cast<int>(at.y) - r, 2 * r + 1,
                                2 * r + 1) & cv::Rect(0, 0, grey.cols, grey.rows);
  if (box.area() == 0) return -1;
  return cv::mean(grey(box))[0];
}

// Makes the corner order independent of the view: the square diagonally before corner 0 is
// black and the one diagonally after the last corner is white (true of every board with one
// odd and one even count of squares, e.g. 9x6 inner corners). Reverses the order otherwise.
void CanonicalizeOrientation(const cv::Mat& grey, const BoardSpec& board,
                             std::vector<cv::Point2f>* corners) {
  if ((board.cols + board.rows) % 2 == 0) return;  // symmetric board: nothing to decide on
  const std::vector<cv::Point2f>& c = *corners;
  const size_t last = c.size() - 1;
  const cv::Point2f first_out = c[0] - 0.5f * ((c[1] - c[0]) + (c[board.cols] - c[0]));
  const cv::Point2f last_out =
      c[last] + 0.5f * ((c[last] - c[last - 1]) + (c[last] - c[last - board.cols]));
  const double radius = 0.15 * MinNeighbourDistancePx(c, board);
  const double before_first = MeanAround(grey, first_out, radius);
  const double after_last = MeanAround(grey, last_out, radius);
  if (before_first < 0 || after_last < 0) return;  // off the image: keep OpenCV's order
  if (before_first > after_last) std::reverse(corners->begin(), corners->end());
}

}  // namespace

StatusOr<cv::Size> ParseBoardSize(const std::string& text) {
  return ParsePair(text, 2, 100, "board size");
}

StatusOr<cv::Size> ParseImageSize(const std::string& text) {
  return ParsePair(text, 1, 100000, "image size");
}

std::vector<cv::Point3f> BoardObjectPoints(const BoardSpec& board) {
  std::vector<cv::Point3f> points;
  points.reserve(board.CornerCount());
  for (int r = 0; r < board.rows; ++r)
    for (int c = 0; c < board.cols; ++c)
      points.emplace_back(static_cast<float>(c * board.square_m),
                          static_cast<float>(r * board.square_m), 0.f);
  return points;
}

double MinNeighbourDistancePx(const std::vector<cv::Point2f>& corners, const BoardSpec& board) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      const cv::Point2f& p = corners[r * board.cols + c];
      if (c + 1 < board.cols) best = std::min(best, cv::norm(corners[r * board.cols + c + 1] - p));
      if (r + 1 < board.rows) best = std::min(best, cv::norm(corners[(r + 1) * board.cols + c] - p));
    }
  }
  return best;
}

int SubPixHalfWindow(double min_neighbour_distance_px, const DetectionOptions& options) {
  const double w = std::floor(options.half_window_fraction * min_neighbour_distance_px);
  return static_cast<int>(std::clamp(w, static_cast<double>(options.min_half_window_px),
                                     static_cast<double>(options.max_half_window_px)));
}

std::optional<BoardDetection> DetectBoard(const cv::Mat& image, const BoardSpec& board,
                                          const DetectionOptions& options) {
  if (image.empty()) return std::nullopt;
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  }
  if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U);
  const cv::Size pattern(board.cols, board.rows);
  std::vector<cv::Point2f> corners;
  bool found = false;
  if (options.detector == CornerDetector::kSectorBased) {
    found = cv::findChessboardCornersSB(grey, pattern, corners,
                                        cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY);
  } else {
    found = cv::findChessboardCorners(
        grey, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  }
  if (!found || static_cast<int>(corners.size()) != board.CornerCount()) return std::nullopt;
  CanonicalizeOrientation(grey, board, &corners);
  BoardDetection detection;
  detection.half_window_px = SubPixHalfWindow(MinNeighbourDistancePx(corners, board), options);
  if (options.detector == CornerDetector::kClassic) {
    const int w = detection.half_window_px;
    cv::cornerSubPix(grey, corners, cv::Size(w, w), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  }
  detection.corners_px = std::move(corners);
  return detection;
}

}  // namespace mocap::calib
