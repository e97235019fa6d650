// How often the tracker's sure labels are wrong, against a synthetic camera's ground truth: per
// frame, each kTracked marker whose tracker is sure of its name (TrackedMarker::identity_sure,
// what the client sends as a label) is on its own marker when its centroid lies within
// `max_offset_px` of that marker's true projection or no other marker's projection is nearer;
// else it is on another marker's blob. The server takes such labels as names for markers it has
// not placed yet, so this is the naming camera's error rate in auto-labelling.
// Units: pixels (distorted image). Markers are matched to the truth by name; names the truth
// does not have are not counted. Failure: none.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "client/tracking/marker_tracker.h"

namespace mocap {

struct LabelAuditCounts {
  uint64_t sure = 0;        // sure labels sent
  uint64_t sure_wrong = 0;  // ... on another marker's blob
  uint64_t unsure = 0;      // tracked, sent unlabelled
};

class LabelAudit {
 public:
  // `truth_names`: the synthetic take's marker names, in the order of Add's true pixels.
  LabelAudit(const std::vector<std::string>& truth_names, double max_offset_px = 1.5);
  // `true_pixels[t]`: marker t's exact projection this frame, nullopt when not in the image.
  void Add(const std::vector<TrackedMarker>& markers,
           const std::vector<std::optional<Eigen::Vector2d>>& true_pixels);
  const LabelAuditCounts& counts() const { return counts_; }
  // "5593 sure labels, 117 on another marker's blob (2.09%), 28789 tracked unsure"
  std::string Summary() const;

 private:
  std::unordered_map<std::string, int> truth_index_;  // by name
  double max_offset_px_;
  LabelAuditCounts counts_;
};

}  // namespace mocap
