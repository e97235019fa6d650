// Marker initialization files for `mocap-client --init FILE.yaml`: the name and approximate pixel
// position of each marker in the first frame (the tracker takes the nearest blob to each).
//
//   markers: [{name: LFHD, x: 312.5, y: 101}, {name: RFHD, x: 340, y: 99}, ...]
//
// Pixels as in common/camera/camera.h. Threading: pure functions.
// Failure: an Error naming the file and what is wrong (unreadable YAML, missing key, empty or
// duplicate or over-long name, non-finite position, more than kMaxMarkers entries).
#pragma once

#include <string>
#include <vector>

#include "client/tracking/marker_tracker.h"
#include "common/util/status.h"

namespace mocap {

StatusOr<std::vector<MarkerTracker::NamedPosition>> ReadInitFile(const std::string& path);
StatusOr<std::vector<MarkerTracker::NamedPosition>> ReadInitFromString(const std::string& yaml,
                                                                       const std::string& source);
Status WriteInitFile(const std::string& path,
                     const std::vector<MarkerTracker::NamedPosition>& markers);

}  // namespace mocap
