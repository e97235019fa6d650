// Robust N-view triangulation of one marker: one wrong 2D point (a mislabelled blob, a merged
// pair, a reflection) must not pull the marker away.
//
// 1. All views: DLT (triangulation.h). If every view reprojects within `inlier_threshold_px`,
//    that is the answer (the common case: no search).
// 2. Otherwise, with 3+ views, every pair of views is triangulated (exhaustive RANSAC over view
//    pairs: at most 120 pairs for 16 cameras) and the pair with the most inliers (ties: smallest
//    summed error) wins; the point is re-triangulated on its inliers and the inliers recomputed.
// 3. Refinement (optional, on by default): Gauss-Newton on the inliers' pixel reprojection error,
//    the maximum-likelihood point under isotropic pixel noise, better than the linear DLT.
//    Where the refined point leaves an inlier beyond the threshold (the fit spreads the error
//    of a biased view, a merged blob, over the others), the worst view goes and the rest is
//    solved again, down to two views.
//
// Input pixels are distorted, as measured; cameras in one common unit. Output in that unit.
// Failure (std::nullopt): fewer than 2 inliers, or 2 views that disagree beyond the threshold —
// a marker is then missing, never a garbage point. Every view returned as an inlier reprojects
// within the threshold.
#pragma once

#include <optional>
#include <vector>

#include "common/geometry/triangulation.h"

namespace mocap {

struct RobustTriangulationOptions {
  double inlier_threshold_px = 2.0;  // a view is an inlier within this reprojection error
  bool refine = true;                // Gauss-Newton on the reprojection error of the inliers
  TriangulationOptions dlt;
};

struct RobustTriangulatedPoint {
  TriangulatedPoint point;  // reprojection errors for the inliers, in the order of `inliers`
  std::vector<int> inliers;  // indices into the observations
};

std::optional<RobustTriangulatedPoint> TriangulateRobust(
    const std::vector<Observation>& observations, const RobustTriangulationOptions& options = {});

// Gauss-Newton refinement of `point_in_world` on the pixel reprojection error of `observations`
// (a few iterations, analytic Jacobian). Returns the refined point, or the input when a step
// fails (point behind a camera).
Eigen::Vector3d RefineReprojection(const std::vector<Observation>& observations,
                                   const Eigen::Vector3d& point_in_world);

}  // namespace mocap
