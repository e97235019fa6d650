// Head motion compensation: removes the head's translation, rotation and uniform scale from the
// face markers, so that only the expression remains.
//
// The reference is the rigid markers' tracked positions in the first frame given to Compensate
// (not the clicked/YAML positions, which are never exactly the centres; a rigid marker not seen
// then keeps its YAML position). Each frame, the similarity transform
// (cv::estimateAffinePartial2D, least squares over every rigid marker seen: no RANSAC, the
// markers are few and known) mapping the reference layout to the rigid markers' current
// positions is estimated, and its inverse is applied to every marker seen that frame: the
// result is where each marker would be had the head kept its first-frame pose.
//
// Units and frames: image pixels, x right, y down, in and out.
// Threading: one instance per thread.
// Failure: with fewer than 3 rigid markers Enabled() is false and Compensate returns the input;
// a frame where fewer than 2 rigid markers are seen (a similarity needs 2 points; 3+ are asked
// for robustness) or the estimate fails gets every marker lost (nullopt).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "client/face/face_markers.h"

namespace mocap {

class HeadCompensation {
 public:
  explicit HeadCompensation(const std::vector<FaceMarker>& markers);

  bool Enabled() const { return rigid_.size() >= 3; }
  int rigid_count() const { return static_cast<int>(rigid_.size()); }

  std::vector<std::optional<cv::Point2f>> Compensate(
      const std::vector<std::optional<cv::Point2f>>& image_px);

 private:
  std::vector<int> rigid_;                 // marker indices
  std::vector<cv::Point2f> reference_px_;  // their first-frame positions
  bool reference_tracked_ = false;
};

}  // namespace mocap
