#include "server/reconstruction/group_triangulation.h"

#include <algorithm>

#include "common/geometry/robust_triangulation.h"

namespace mocap {
namespace {

// A view is an outlier beyond 1 px: well above centroid noise (0.05 px noise-free, 0.2-0.3 px
// for a webcam), well below the bias of a merged blob or a neighbour's blob (1-5 px).
RobustTriangulationOptions ServerTriangulationOptions() {
  RobustTriangulationOptions options;
  options.inlier_threshold_px = 1.0;
  return options;
}

}  // namespace

Frame3D TriangulateGroup(const Group& group, const std::vector<const Camera*>& cameras_by_slot,
                         int marker_count) {
  Frame3D result;
  result.sequence = group.sequence;
  result.views = static_cast<int>(group.views.size());
  if (group.views.empty()) return result;
  // Whatever order the views are in (GroupReconstructor sorts them by camera id).
  const auto [earliest, latest] = std::minmax_element(
      group.views.begin(), group.views.end(),
      [](const View& a, const View& b) { return a.capture_server_t_ns < b.capture_server_t_ns; });
  result.t_ns = earliest->capture_server_t_ns;
  result.last_view_t_ns = latest->capture_server_t_ns;
  if (marker_count <= 0) return result;
  result.markers.resize(marker_count);

  std::vector<std::vector<Observation>> observations(marker_count);
  for (const View& view : group.views) {
    const int slot = view.camera_slot;
    if (slot < 0 || slot >= static_cast<int>(cameras_by_slot.size())) continue;
    const Camera* camera = cameras_by_slot[slot];
    if (camera == nullptr) continue;
    for (const protocol::Point2D& p : view.frame.points) {
      if (p.marker_index < 0 || p.marker_index >= marker_count) continue;
      std::vector<int>& slots = result.markers[p.marker_index].camera_slots;
      if (!slots.empty() && slots.back() == slot) continue;  // the same label twice
      slots.push_back(slot);
      observations[p.marker_index].push_back({camera, {p.x, p.y}});
    }
  }
  for (int m = 0; m < marker_count; ++m) {
    Marker3D& marker = result.markers[m];
    if (observations[m].size() < 2) {
      marker.camera_slots.clear();
      continue;
    }
    const auto robust = TriangulateRobust(observations[m], ServerTriangulationOptions());
    if (!robust) {
      marker.camera_slots.clear();
      continue;
    }
    marker.position_m = robust->point.point_in_world;
    marker.rms_reprojection_px = robust->point.rms_reprojection_error_px;
    std::vector<int> inlier_slots;
    for (int i : robust->inliers) inlier_slots.push_back(marker.camera_slots[i]);
    marker.camera_slots = std::move(inlier_slots);
  }
  return result;
}

}  // namespace mocap
