// MarkerLabeller::LabelNewMarkers and MatchAcrossCameras: markers never measured (or lost for
// longer than they are extrapolated), named by the clients (see marker_labeller.h). Units: pixels
// (distorted image), metres; groups are counted by sequence number.
#include <algorithm>
#include <cmath>

#include "common/geometry/triangulation.h"
#include "server/reconstruction/marker_labeller.h"

namespace mocap {

void MarkerLabeller::LabelNewMarkers(std::vector<ViewLabels>* views, uint64_t sequence,
                                     int marker_count) {
  std::vector<std::optional<Eigen::Vector3d>> live_positions(marker_count);
  for (int m = 0; m < marker_count; ++m)
    if (IsLive(tracks_[m], sequence)) live_positions[m] = Predict(tracks_[m], sequence);
  for (int m = 0; m < marker_count; ++m) {
    if (!Unplaced(tracks_[m], sequence)) continue;
    const bool long_lost = tracks_[m].ever_measured;
    // The clients' labels for it on points nothing else claimed (the first per camera).
    std::vector<std::pair<size_t, int>> named;
    for (size_t v = 0; v < views->size(); ++v) {
      const ViewLabels& view = (*views)[v];
      if (view.marker_taken[m]) continue;
      const auto& points = view.view->frame.points;
      for (size_t p = 0; p < points.size(); ++p) {
        if (points[p].marker_index != m || view.point_taken[p]) continue;
        named.push_back({v, static_cast<int>(p)});
        break;
      }
    }
    if (long_lost && named.size() != 1) continue;
    if (named.size() == 1) {  // one camera named it: find it in the others
      const auto found = MatchAcrossCameras(*views, named[0], m, live_positions);
      if (!found) continue;
      // A client's name for a marker it lost long ago may be on a neighbour's blob that its
      // tracker followed (LTOE's on LMT5's in the 3-camera demo, after the take's LTOE glitch):
      // not where another marker nothing places could be, nor breaking a rigid distance.
      if (long_lost && (OtherUnplacedMarkerCouldBeAt(m, found->second, sequence) ||
                        !RigidSupport(tracks_[m], found->second, live_positions)))
        continue;
      named = found->first;
      live_positions[m] = found->second;  // no other new marker on the same spot
    }
    for (const auto& [v, p] : named) {
      ViewLabels& view = (*views)[v];
      view.label[p] = m;
      view.point_taken[p] = true;
      view.marker_taken[m] = true;
    }
  }
}

std::optional<std::pair<std::vector<std::pair<size_t, int>>, Eigen::Vector3d>>
MarkerLabeller::MatchAcrossCameras(
    const std::vector<ViewLabels>& views, std::pair<size_t, int> named, int m,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  auto pixel_of = [&](size_t v, int p) { return PixelOf(views[v], p); };
  auto free_unlabelled = [&](size_t v, int p) {
    return !views[v].point_taken[p] &&
           views[v].view->frame.points[p].marker_index == protocol::kUnlabeled;
  };
  const auto [v0, p0] = named;
  std::vector<std::vector<int>> free(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    if (v == v0) continue;
    for (size_t p = 0; p < views[v].view->frame.points.size(); ++p)
      if (free_unlabelled(v, static_cast<int>(p))) free[v].push_back(static_cast<int>(p));
  }
  MergedCentres merged_centres;  // worked out for a camera when first asked
  struct Hypothesis {
    std::vector<std::pair<size_t, int>> points;  // its clean points
    int cameras = 0;                             // with the merged blobs that confirm it
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  };
  Hypothesis best, second;
  for (size_t v = 0; v < views.size(); ++v) {
    if (v == v0) continue;
    for (const int p : free[v]) {
      const auto pair =
          TriangulateDlt({{views[v0].camera, pixel_of(v0, p0)}, {views[v].camera, pixel_of(v, p)}});
      if (!pair || pair->rms_reprojection_error_px > options_.reacquire_inlier_px) continue;
      const Eigen::Vector3d& x = pair->point_in_world;
      bool on_live = false;
      for (const auto& live : live_positions)
        on_live = on_live || (live && (x - *live).norm() < options_.min_marker_separation_m);
      if (on_live) continue;
      Hypothesis h{{named, {v, p}}, 0, x};
      AddSupport(views, free, x, &h.points);
      if (!DropMergedLooking(Track{}, views, x, &h.points)) continue;
      h.cameras = static_cast<int>(h.points.size()) +
                  MergedConfirmations(views, m, x, h.points, v0, live_positions, &merged_centres);
      // The same 3D point found again from another of its views is not a rival.
      if (best.cameras > 0 && (x - best.position_m).norm() < options_.min_marker_separation_m)
        continue;
      if (h.cameras > best.cameras) {
        second = std::move(best);
        best = std::move(h);
      } else if (h.cameras > second.cameras) {
        second = std::move(h);
      }
    }
  }
  // Along the named point's epipolar lines, the match the most cameras confirm; at least three
  // cameras in all, and no rival as well confirmed elsewhere.
  if (best.cameras < options_.min_views_to_name) return std::nullopt;
  if (second.cameras == best.cameras) return std::nullopt;
  return std::make_pair(best.points, best.position_m);
}

}  // namespace mocap
