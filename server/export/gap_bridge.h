// Short gaps of the labelled take bridged from the groups' own 2D points, on export: where a
// marker is missing for at most `max_gap` groups between two measurements, its path through the
// gap (a cubic Hermite curve through the measurements on each side, velocities from the group
// before and after) says where to look for it. In each camera the point nearest the path's
// projection, within the search radius (below), is the marker's when every other marker of the
// group (measured, or on a gap's path) projects at least twice as far from it plus
// `clearance_px`: a merged blob's centroid lies between its markers, a neighbour's blob on the
// neighbour; either is nobody's. A measured marker whose views (`camera_masks`) leave that camera
// out is either hidden there (dropout) or merged into a blob the labeller would not measure it
// on: it takes the point when the point is nearer its projection than the path's, or when the
// blob is larger than `lone_area_ratio` times a lone marker's at the path's depth (below), and
// nothing otherwise. Unless that marker projects within `shared_px` of the path's
// projection: the point is then near both, the marker's as much as the other's, and off the
// marker's projection by that much at most (a neighbour hidden there by dropout, or merged). Such
// a shared point adds to the marker's views but cannot make them: it may be the other's alone
// (the marker hidden in that camera), and a position from it would be invented. With two cameras
// or more whose point is the marker's alone, the robust triangulation of the marker's points
// (the server's, 1 px inlier threshold) is its position if it is near the path (below), clear of
// every other marker by `min_separation_m`, and its reprojection error within max_rms_ratio
// times the take's median (and min_rms_bound_px).
//
// What it catches: the samples the labeller refused although two cameras or more saw the
// marker apart (a blob its area test calls merged, a neighbour's prediction through dropout on
// the marker's blob). Every position taken is a triangulation of that group's own 2D points;
// the path only says where to look: nothing is interpolated.
//
// Rows: [group][marker], positions in metres (world), NaN x: missing. Threading: pure, apart
// from calling `views_of`. Failure: `views_of`'s error is returned, the rows unchanged.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "common/camera/camera.h"
#include "common/util/status.h"
#include "server/export/backward_fill.h"  // PassRows, CameraMasks

namespace mocap {

struct GapBridgeOptions {
  int max_gap = 4;  // groups: at 120 Hz the path is then within ~5 mm
  // Around the path's projection: the offset bound seen from the camera plus the reprojection
  // error bound, at most search_radius_px.
  double search_radius_px = 2.0;
  double clearance_px = 0.5;
  double shared_px = 0.5;
  // Of the triangulation from the path: offset_ratio times the take's median distance between a
  // measurement and the path through its neighbours (0.4 mm noise-free on the CMU walk, 4.1-4.4
  // mm with 0.2 px noise), within [min_offset_m, max_offset_m].
  double offset_ratio = 4;
  double min_offset_m = 0.001;
  double max_offset_m = 0.010;
  double min_separation_m = 0.012;  // MarkerLabellerOptions::min_marker_separation_m
  double max_rms_ratio = 3;         // BackwardFillOptions::max_rms_ratio
  double min_rms_bound_px = 0.1;
  // A lone marker's blob at depth z (blob_size.h): pi (R f / z + blob_edge_px)^2 px, R f (radius
  // times focal length) the median, over the view's markers measured on a point of their own
  // (nearest their projection within own_point_px, no other marker's within 3 px), of
  // (sqrt(area / pi) - blob_edge_px) z. MarkerLabellerOptions::blob_edge_px and
  // merged_min_area_ratio (above it, two markers' blob). No such marker in the view: no lone
  // size known, and no blob is taken on the area.
  double blob_edge_px = 0.5;
  double lone_area_ratio = 1.15;
  double own_point_px = 0.5;
};

// One camera's view of a group: its calibration and every 2D point it sent (distorted pixels,
// whatever their labels).
struct BridgeView {
  const Camera* camera = nullptr;
  std::vector<Eigen::Vector2d> points_px;
  std::vector<float> area_px;  // per point: its blob's area (0: unknown)
  int slot = -1;               // the camera's slot (bit of camera_masks); -1: unknown
};

// CameraMasks (backward_fill.h): slots of 64 and up are never in a mask; such a marker counts
// as seen by all.

// Where a gap's path puts marker `marker` in `group`.
struct GapSample {
  size_t group = 0;
  size_t marker = 0;
  Eigen::Vector3d path_m = Eigen::Vector3d::Zero();
};

using GroupViewsFn = std::function<StatusOr<std::vector<BridgeView>>(size_t group)>;

// Every sample of a gap of at most `max_gap` groups with a measurement on each side.
std::vector<GapSample> FindShortGaps(const PassRows& rows, int max_gap);

// Bridges what it can of `rows`' short gaps. `rms_px[group][marker]`: the measurements'
// reprojection errors (0: unknown), for the take's median; `camera_masks` the cameras that
// measured them (may be empty: all unknown). `bridged` (sized like rows) marks what was taken.
// Returns the samples taken.
StatusOr<int> BridgeShortGaps(PassRows* rows, const std::vector<std::vector<float>>& rms_px,
                              const CameraMasks& camera_masks, const GroupViewsFn& views_of,
                              std::vector<std::vector<bool>>* bridged,
                              const GapBridgeOptions& options = {});

}  // namespace mocap
