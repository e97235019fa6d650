// Gaps of the forward labelling filled from a backward one: the take labelled again from its
// last group to its first (time reversed) follows a marker from where the forward pass found it
// again back into the groups where the forward pass had lost it (or had not found it yet).
//
// The backward pass's measurements of marker m come in track segments (MarkerLabeller::Segment:
// one track following the marker, coasting through a few groups included). Where both passes
// measured m they
// - join: within `join_tolerance_m` (the same 2D points give the same point);
// - disagree: one of them is on another marker's blobs: farther apart than `far_apart_m`, or
//   than `min_separation_m` with the backward point on another marker of the forward pass;
// - or are near: 12-24 mm apart and on nothing else, one is a merged blob's biased measurement
//   (LBHD, 14.5 mm off backwards and 2.5 mm forwards where the forward pass found it again, had
//   kept 9 groups of clean backward measurements out).
// Where the two are near or disagree and the backward point was triangulated from at least
// `outvote_views` more cameras than the forward one (both known), the backward point is the
// better measurement: it replaces the forward one, if it passes the checks a fill does (below),
// and counts as a join. (CMU walk, 0.2 px noise: forward points from 2 cameras 28-52 mm off
// where the backward pass had the marker from 4 or 5 within 9 mm, e.g. LBHD of seed 121 at
// frame 73, LMT5 of seed 231 at frame 193, each keeping the gap next to it unfilled; near ones
// from fewer cameras, 1-24 mm apart, are noisier.)
// A group where the forward pass has m missing takes the backward position when, in its
// segment, the nearest join or disagreement before it or after it is a join and neither is a
// disagreement (the backward track followed m from where both agree, and nothing says it left
// it), unless it is within `min_separation_m` of another marker's forward position, or its
// reprojection error exceeds max_rms_ratio times the backward pass's median (and
// min_rms_bound_px): two cameras alone cannot vote out a blob that is not the marker's, and its
// error shows (CMU walk, 0.2 px noise: 0.69-0.71 px for the two fills 20-33 mm off, against a
// median of 0.12 px). Where the other marker within min_separation_m is one forward point n
// seen by outvote_views fewer cameras than the backward point, the backward pass has n
// elsewhere or nowhere there, and the groups nearest it where both passes measured n disagree
// on it (apart, or outvoted) and none joins, n was measured on m's blobs: n's point goes
// (BackwardFillCounts::taken_back) and m's is filled (CMU walk, seed 231: LMT5 on LTOE's blobs
// from 2 cameras, LTOE from 3 backwards; seed 141, where the nearest groups joined, is why the
// disagreement must be there). Every position taken is a triangulation of that group's own 2D
// points; nothing is interpolated.
//
// Rows: [group][marker], positions in metres, NaN x: missing; both passes have the same groups
// in the same (forward) order. Threading: pure. Failure: rows of different shapes are an error.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/util/status.h"

namespace mocap {

struct BackwardFillOptions {
  // The same 2D points give the same triangulation; merged-blob refinement with the other
  // markers' predictions can move it a little.
  double join_tolerance_m = 0.001;
  double min_separation_m = 0.012;  // MarkerLabellerOptions::min_marker_separation_m
  double far_apart_m = 0.024;       // two of those: certainly not the same blobs
  double max_rms_ratio = 3;         // MarkerLabellerOptions::earlier_max_rms_ratio
  double min_rms_bound_px = 0.1;    // MarkerLabellerOptions::earlier_min_rms_px
  int outvote_views = 1;            // 0: never replaces a forward point
};

using PassRows = std::vector<std::vector<Eigen::Vector3d>>;
// Per group and marker: bit s set when camera slot s measured it; 0: unknown.
using CameraMasks = std::vector<std::vector<uint64_t>>;

// The backward pass: per group and marker, its position, reprojection error (px, 0: unknown)
// and track segment (0: none, never taken).
struct BackwardPassRows {
  PassRows positions_m;
  std::vector<std::vector<float>> rms_px;
  std::vector<std::vector<uint32_t>> segment;
  CameraMasks camera_mask;  // empty: unknown everywhere
};

// The reprojection error above which a measurement added to a take is not taken: `ratio` times
// the median of `rms_px` over the measured samples of `rows` (0: unknown, left out), at least
// `min_px`; infinite when no error is known.
double MedianErrorBoundPx(const PassRows& rows, const std::vector<std::vector<float>>& rms_px,
                          double ratio, double min_px);

struct BackwardFillCounts {
  int filled = 0;    // forward gaps filled
  int replaced = 0;  // forward points replaced by backward ones seen by more cameras
  // Forward points of another marker on a filled backward point, seen by fewer cameras than
  // it, made missing (the forward pass measured that marker on the filled one's blobs).
  int taken_back = 0;
};

// Fills `forward` (measured by the cameras `forward_cameras`, empty: unknown) from `backward`
// (see above); `changed[group][marker]` marks the samples filled or replaced (sized like
// `forward`).
StatusOr<BackwardFillCounts> FillFromBackwardPass(PassRows* forward,
                                                  const CameraMasks& forward_cameras,
                                                  const BackwardPassRows& backward,
                                                  std::vector<std::vector<bool>>* changed,
                                                  const BackwardFillOptions& options = {});

}  // namespace mocap
