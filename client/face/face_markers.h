// The face marker file of `mocap-face --markers FILE.yaml`: each marker's name and first-frame
// pixel position, nose first (the nose is the origin of every reported position).
//
//   %YAML:1.0            (optional)
//   markers: [{name: nose, x: 320, y: 240}, {name: rigid_forehead, x: 318, y: 150}, ...]
//
// A marker is rigid (it moves with the head only, used for head motion compensation) when its
// name starts with "rigid_" or its entry has `rigid: 1` (or `rigid: true`).
// Units: pixels of the first frame, x right, y down (image coordinates).
// Threading: pure functions; reentrant.
// Failure: an Error naming the file, the entry and what is wrong (no list, too many markers,
// missing/duplicate/overlong name, non-finite position).
#pragma once

#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

#include "common/util/status.h"

namespace mocap {

struct FaceMarker {
  std::string name;
  cv::Point2f first_px;  // first-frame image position (x right, y down)
  bool rigid = false;
};

constexpr int kMaxFaceMarkers = 64;

StatusOr<std::vector<FaceMarker>> ParseFaceMarkers(const std::string& yaml,
                                                   const std::string& source);
StatusOr<std::vector<FaceMarker>> ReadFaceMarkersFile(const std::string& path);

}  // namespace mocap
