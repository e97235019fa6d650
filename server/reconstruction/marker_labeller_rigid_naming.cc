// MarkerLabeller::NameByRigidPartners (see MarkerLabellerOptions::rigid_naming_support).
// Units: pixels (distorted image), metres; groups are counted by sequence number.
#include <algorithm>
#include <cmath>

#include "common/geometry/triangulation.h"
#include "server/reconstruction/marker_labeller.h"

namespace mocap {

namespace {

constexpr size_t kMaxRigidCandidatesPerView = 8;

}  // namespace

std::vector<std::vector<int>> MarkerLabeller::RigidNamingCandidates(
    const std::vector<ViewLabels>& views, int m, const Eigen::Vector3d& centre_m,
    double reach_m) const {
  std::vector<std::vector<int>> candidates(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewLabels& view = views[v];
    if (view.marker_taken[m]) continue;
    const auto centre_px = view.camera->ProjectToPixel(centre_m);
    const double depth_m = view.camera->PointInCam(centre_m).z();
    if (!centre_px || depth_m <= 0) continue;
    const double reach_px = reach_m * view.camera->intrinsics.fx / depth_m + options_.gate_px;
    const auto& points = view.view->frame.points;
    std::vector<std::pair<double, int>> by_distance;
    for (size_t p = 0; p < points.size(); ++p) {
      const int label = points[p].marker_index;
      if (view.point_taken[p] ||
          (label != protocol::kUnlabeled && label != protocol::kMerged && label != m))
        continue;
      const double d = (PixelOf(view, static_cast<int>(p)) - *centre_px).norm();
      if (d <= reach_px) by_distance.push_back({d, static_cast<int>(p)});
    }
    candidates[v] = NearestPoints(std::move(by_distance), kMaxRigidCandidatesPerView);
  }
  return candidates;
}

std::optional<MarkerLabeller::RigidNaming> MarkerLabeller::FindByRigidPartners(
    const std::vector<ViewLabels>& views, int m,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  // Its nearest live rigid partners (the same body segment, the most rigid): where it can be is
  // within their distances of them.
  std::vector<std::pair<double, size_t>> by_distance;
  for (size_t n = 0; n < live_positions.size(); ++n) {
    if (static_cast<int>(n) == m || !live_positions[n] || !PairTolerance(m, n)) continue;
    by_distance.push_back({pair_distances_[PairIndex(m, n)].mean_m, n});
  }
  const size_t wanted = static_cast<size_t>(options_.rigid_naming_support);
  if (by_distance.size() < wanted) return std::nullopt;
  std::partial_sort(by_distance.begin(), by_distance.begin() + wanted, by_distance.end());
  by_distance.resize(wanted);
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  double reach_m = 0;
  for (const auto& [mean_m, n] : by_distance) {
    centre_m += *live_positions[n] / static_cast<double>(wanted);
    reach_m = std::max(reach_m, mean_m + *PairTolerance(m, n));
  }
  const auto fits_partners = [&](const Eigen::Vector3d& x) {
    for (size_t n = 0; n < live_positions.size(); ++n) {
      if (static_cast<int>(n) != m && live_positions[n] &&
          (x - *live_positions[n]).norm() < options_.min_marker_separation_m)
        return false;  // on a live marker: its leftover blobs
    }
    return std::all_of(by_distance.begin(), by_distance.end(), [&](const auto& partner) {
      const size_t n = partner.second;
      return PairFits(m, n, (x - *live_positions[n]).norm()).value_or(false);
    });
  };
  const std::vector<std::vector<int>> candidates =
      RigidNamingCandidates(views, m, centre_m, reach_m);
  const std::vector<size_t> pair_views = PairViews(candidates);
  std::optional<RigidNaming> best, rival;
  for (size_t i = 0; i < pair_views.size(); ++i) {
    for (size_t j = i + 1; j < pair_views.size(); ++j) {
      const size_t a = pair_views[i], b = pair_views[j];
      for (const int pa : candidates[a]) {
        for (const int pb : candidates[b]) {
          const auto pair = TriangulateDlt(
              {{views[a].camera, PixelOf(views[a], pa)}, {views[b].camera, PixelOf(views[b], pb)}});
          if (!pair || pair->rms_reprojection_error_px > options_.reacquire_inlier_px) continue;
          const Eigen::Vector3d& x = pair->point_in_world;
          if (!fits_partners(x)) continue;
          RigidNaming h{{{a, pa}, {b, pb}}, x};
          AddSupport(views, candidates, x, &h.points);
          if (!DropMergedLooking(tracks_[m], views, x, &h.points, options_.merged_min_area_ratio))
            continue;
          std::sort(h.points.begin(), h.points.end());
          if (best && ((x - best->position_m).norm() < options_.min_marker_separation_m ||
                       h.points == best->points)) {
            if (h.points.size() > best->points.size()) best = std::move(h);
            continue;
          }
          if (!best || h.points.size() > best->points.size()) {
            rival = std::move(best);
            best = std::move(h);
          } else if (!rival || h.points.size() > rival->points.size()) {
            rival = std::move(h);
          }
        }
      }
    }
  }
  // Two points at its partners' distances (its mirror image across them, or another marker's
  // blob): neither.
  if (!best || rival) return std::nullopt;
  return best;
}

void MarkerLabeller::NameByRigidPartners(std::vector<ViewLabels>* views, uint64_t sequence,
                                         int marker_count) {
  if (options_.rigid_naming_support <= 0) return;
  std::vector<std::optional<Eigen::Vector3d>> live_positions(marker_count);
  for (int m = 0; m < marker_count; ++m)
    if (IsLive(tracks_[m], sequence) && tracks_[m].velocity_known)
      live_positions[m] = Predict(tracks_[m], sequence);
  std::vector<std::pair<int, RigidNaming>> found;
  for (int m = 0; m < marker_count; ++m) {
    if (!Unplaced(tracks_[m], sequence)) continue;
    if (std::any_of(views->begin(), views->end(),
                    [&](const ViewLabels& v) { return v.marker_taken[m]; }))
      continue;
    if (auto naming = FindByRigidPartners(*views, m, live_positions))
      found.push_back({m, std::move(*naming)});
  }
  // A point two markers could be is neither's.
  const auto shares_point = [&](size_t i) {
    for (size_t j = 0; j < found.size(); ++j) {
      if (j == i) continue;
      for (const auto& vp : found[i].second.points)
        if (std::find(found[j].second.points.begin(), found[j].second.points.end(), vp) !=
            found[j].second.points.end())
          return true;
    }
    return false;
  };
  for (size_t i = 0; i < found.size(); ++i) {
    if (shares_point(i)) continue;
    const int m = found[i].first;
    for (const auto& [v, p] : found[i].second.points) {
      ViewLabels& view = (*views)[v];
      view.label[p] = m;
      view.point_taken[p] = true;
      view.marker_taken[m] = true;
    }
  }
}

}  // namespace mocap
