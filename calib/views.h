// Board views: expanding image patterns and detecting the board in each image file.
//
// Patterns are shell globs (glob(3)); a pattern without wildcard characters is taken as a file
// name. Results are sorted by file name. Pixels as in common/camera/camera.h.
//
// Failure: an Error naming the file for an unreadable image, an image whose size differs from
// the first one, or a pattern that matches nothing. A board that is not found is not an error
// here: the file is listed in `skipped`. Threading: no shared state; progress goes to `progress`.
#pragma once

#include <opencv2/core.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "calib/board.h"
#include "common/util/status.h"

namespace mocap::calib {

struct BoardView {
  std::string name;  // file name (or a label for synthetic views)
  std::vector<cv::Point2f> corners_px;
  int half_window_px = 0;
};

struct DetectedViews {
  cv::Size image_size;
  std::vector<BoardView> views;       // images where the board was found, in file order
  std::vector<std::string> skipped;   // images where it was not
  std::vector<bool> found;            // one per input file, in input order
};

StatusOr<std::vector<std::string>> ExpandImagePatterns(const std::vector<std::string>& patterns);

// Loads every file, detects the board, prints "[i/n] NAME: 54 corners" (or "board not found").
StatusOr<DetectedViews> DetectBoardInFiles(const std::vector<std::string>& files,
                                           const BoardSpec& board,
                                           const DetectionOptions& options,
                                           std::ostream* progress);

}  // namespace mocap::calib
