// Gaps of the forward labelling filled from a backward one: the take labelled again from its
// last group to its first (time reversed) follows a marker from where the forward pass found it
// again back into the frames where the forward pass had lost it (or had not found it yet).
//
// A run of groups where marker m is missing forwards and measured backwards is taken from the
// backward pass only when the backward track joins the forward one: in the group just after the
// run (where the backward pass came from) both passes measured m within `join_tolerance_m` of
// each other, and in the group just before it they do not disagree (both measured, farther
// apart). The backward track is measured in every group of the run (no coasting: the run ends
// where it is missing). A backward position within `min_separation_m` of another marker's
// forward position is another marker's blobs: the run is not taken. A backward measurement
// whose reprojection error exceeds max_rms_ratio times the backward pass's median (and
// min_rms_bound_px) counts as missing: two cameras alone cannot vote out a blob that is not
// the marker's, and its error shows (CMU walk, 0.2 px noise: 0.69-0.71 px for the two fills
// 20-33 mm off, against a median of 0.12 px).
// Every position taken is a triangulation of that group's own 2D points; nothing is
// interpolated.
//
// Rows: [group][marker], positions in metres, NaN x: missing; both passes have the same groups
// in the same (forward) order. Threading: pure. Failure: rows of different sizes are an error.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "common/util/status.h"

namespace mocap {

struct BackwardFillOptions {
  // The same 2D points give the same triangulation; merged-blob refinement with the other
  // markers' predictions can move it a little.
  double join_tolerance_m = 0.001;
  double min_separation_m = 0.012;  // MarkerLabellerOptions::min_marker_separation_m
  double max_rms_ratio = 3;          // MarkerLabellerOptions::earlier_max_rms_ratio
  double min_rms_bound_px = 0.1;     // MarkerLabellerOptions::earlier_min_rms_px
};

using PassRows = std::vector<std::vector<Eigen::Vector3d>>;
using PassErrors = std::vector<std::vector<float>>;  // rms reprojection error, px (0: unknown)

// Fills `forward` from `backward` (see above); `backward_rms_px` is shaped like `backward`,
// `taken[group][marker]` marks what was taken (sized like `forward`). Returns the samples
// taken.
StatusOr<int> FillFromBackwardPass(PassRows* forward, const PassRows& backward,
                                   const PassErrors& backward_rms_px,
                                   std::vector<std::vector<bool>>* taken,
                                   const BackwardFillOptions& options = {});

}  // namespace mocap
