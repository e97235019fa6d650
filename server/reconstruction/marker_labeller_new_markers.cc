// MarkerLabeller::LabelNewMarkers and MatchAcrossCameras: markers never measured (or lost for
// longer than they are extrapolated), named by the clients (see marker_labeller.h). Units: pixels
// (distorted image), metres; groups are counted by sequence number.
#include <algorithm>
#include <cmath>
#include <map>

#include "common/geometry/triangulation.h"
#include "server/reconstruction/marker_labeller.h"

namespace mocap {

namespace {

// The merged blob nearest a given position (protocol::IsGivenPosition) in its view, or -1.
int NearestMergedBlob(const std::vector<protocol::Point2D>& points, int given) {
  int nearest = -1;
  double nearest_px = INFINITY;
  for (size_t p = 0; p < points.size(); ++p) {
    if (points[p].marker_index != protocol::kMerged) continue;
    const double d = std::hypot(points[p].x - points[given].x, points[p].y - points[given].y);
    if (d < nearest_px) nearest_px = d, nearest = static_cast<int>(p);
  }
  return nearest;
}

}  // namespace

std::vector<std::pair<size_t, int>> MarkerLabeller::NamedPoints(
    const std::vector<ViewLabels>& views, int m) const {
  std::vector<std::pair<size_t, int>> named;
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewLabels& view = views[v];
    if (view.marker_taken[m]) continue;
    const auto& points = view.view->frame.points;
    for (size_t p = 0; p < points.size(); ++p) {
      if (points[p].marker_index != m || view.point_taken[p]) continue;
      named.push_back({v, static_cast<int>(p)});
      break;
    }
  }
  return named;
}

std::optional<MarkerLabeller::NewMarkerMatch> MarkerLabeller::FindNewMarker(
    const std::vector<ViewLabels>& views, int m, uint64_t sequence,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  const bool long_lost = tracks_[m].ever_measured;
  NewMarkerMatch match{NamedPoints(views, m), std::nullopt};
  if (match.points.empty() || (long_lost && match.points.size() != 1)) return std::nullopt;
  if (match.points.size() > 1) return match;
  // One camera named it: find it in the others.
  const auto found = MatchAcrossCameras(views, match.points[0], m, live_positions);
  if (!found) return std::nullopt;
  // A client's name for a marker it lost long ago may be on a neighbour's blob that its
  // tracker followed (LTOE's on LMT5's in the 3-camera demo, after the take's LTOE glitch):
  // not where another marker nothing places could be, nor breaking a rigid distance.
  if (long_lost && (OtherUnplacedMarkerCouldBeAt(m, found->second, sequence) ||
                    !RigidSupport(tracks_[m], found->second, live_positions)))
    return std::nullopt;
  return NewMarkerMatch{found->first, found->second};
}

void MarkerLabeller::ApplyNewMarker(std::vector<ViewLabels>* views, int m,
                                    const std::vector<std::pair<size_t, int>>& points) {
  for (const auto& [v, p] : points) {
    ViewLabels& view = (*views)[v];
    // A given position names the marker but is no measurement: the camera sees it merged.
    view.label[p] =
        protocol::IsGivenPosition(view.view->frame.points[p]) ? protocol::kUnlabeled : m;
    view.point_taken[p] = true;
    view.marker_taken[m] = true;
  }
}

std::optional<Eigen::Vector2d> MarkerLabeller::SeenFromGivenView(
    const std::vector<ViewLabels>& views, const std::vector<std::pair<size_t, int>>& points) {
  std::vector<Observation> measured;
  std::optional<size_t> given_view;
  for (const auto& [v, p] : points) {
    if (protocol::IsGivenPosition(views[v].view->frame.points[p]))
      given_view = v;
    else
      measured.push_back({views[v].camera, PixelOf(views[v], p)});
  }
  const auto x = TriangulateDlt(measured);
  if (!given_view || !x) return std::nullopt;
  return views[*given_view].camera->ProjectToPixel(x->point_in_world);
}

std::optional<std::vector<int>> MarkerLabeller::GivenOrder(
    const std::vector<ViewLabels>& views, const std::vector<int>& members,
    const std::vector<NewMarkerMatch>& found) const {
  const size_t n = members.size();
  std::vector<Eigen::Vector2d> given_px(n);
  for (size_t j = 0; j < n; ++j) {
    const auto named = NamedPoints(views, members[j]);
    if (named.size() != 1) return std::nullopt;
    given_px[j] = PixelOf(views[named[0].first], named[0].second);
  }
  std::vector<std::vector<double>> miss_px(n, std::vector<double>(n));  // [found k][given j]
  for (size_t k = 0; k < n; ++k) {
    const auto seen = SeenFromGivenView(views, found[k].points);
    if (!seen) return std::nullopt;
    for (size_t j = 0; j < n; ++j) miss_px[k][j] = (*seen - given_px[j]).norm();
  }
  std::vector<int> order(n), best;
  for (size_t k = 0; k < n; ++k) order[k] = static_cast<int>(k);
  double best_px = INFINITY, second_px = INFINITY;
  do {
    double total_px = 0;
    for (size_t k = 0; k < n; ++k) total_px += miss_px[k][order[k]];
    if (total_px < best_px) {
      second_px = best_px;
      best_px = total_px;
      best = order;
    } else {
      second_px = std::min(second_px, total_px);
    }
  } while (std::next_permutation(order.begin(), order.end()));
  if (second_px - best_px < options_.given_order_margin_px) return std::nullopt;
  for (size_t k = 0; k < n; ++k)
    if (miss_px[k][best[k]] > options_.given_fit_px) return std::nullopt;
  return best;
}

void MarkerLabeller::LabelNewMarkers(std::vector<ViewLabels>* views, uint64_t sequence,
                                     int marker_count) {
  std::vector<std::optional<Eigen::Vector3d>> live_positions(marker_count);
  for (int m = 0; m < marker_count; ++m)
    if (IsLive(tracks_[m], sequence)) live_positions[m] = Predict(tracks_[m], sequence);
  const std::vector<std::vector<int>> together = GivenOnOneBlob(*views, sequence, marker_count);
  std::vector<bool> done(marker_count, false);
  for (int m = 0; m < marker_count; ++m) {
    if (done[m] || !Unplaced(tracks_[m], sequence)) continue;
    if (together[m].size() < 2) {
      const auto found = FindNewMarker(*views, m, sequence, live_positions);
      if (!found) continue;
      ApplyNewMarker(views, m, found->points);
      if (found->position_m) live_positions[m] = found->position_m;  // no other on the spot
      continue;
    }
    // Each found in turn (each taking its points from the next), then told apart by the given
    // positions: the one the other cameras put nearest a marker's given pixel is that marker.
    for (const int n : together[m]) done[n] = true;
    // Every assignment is tried (GivenOrder): more than a few is an untrusted client's doing.
    if (together[m].size() > static_cast<size_t>(options_.max_given_on_one_blob)) continue;
    std::vector<ViewLabels> tried = *views;
    auto tried_positions = live_positions;
    std::vector<NewMarkerMatch> found;
    for (const int n : together[m]) {
      auto match = FindNewMarker(tried, n, sequence, tried_positions);
      if (!match) break;
      ApplyNewMarker(&tried, n, match->points);
      tried_positions[n] = match->position_m;
      found.push_back(std::move(*match));
    }
    if (found.size() != together[m].size()) continue;
    const auto order = GivenOrder(*views, together[m], found);
    if (!order) continue;
    for (size_t k = 0; k < found.size(); ++k) {
      const int named = together[m][(*order)[k]];
      ApplyNewMarker(views, named, found[k].points);
      live_positions[named] = found[k].position_m;
    }
  }
}

std::vector<std::vector<int>> MarkerLabeller::GivenOnOneBlob(const std::vector<ViewLabels>& views,
                                                             uint64_t sequence,
                                                             int marker_count) const {
  std::vector<std::vector<int>> together(marker_count);
  std::map<std::pair<size_t, int>, int> first_on_blob;
  for (int m = 0; m < marker_count; ++m) {
    if (!Unplaced(tracks_[m], sequence) || tracks_[m].ever_measured) continue;
    const auto named = NamedPoints(views, m);
    if (named.size() != 1) continue;
    const auto& points = views[named[0].first].view->frame.points;
    if (!protocol::IsGivenPosition(points[named[0].second])) continue;
    const std::pair<size_t, int> blob{named[0].first, NearestMergedBlob(points, named[0].second)};
    const auto [it, first] = first_on_blob.emplace(blob, m);
    together[it->second].push_back(m);
  }
  return together;
}

std::optional<std::pair<std::vector<std::pair<size_t, int>>, Eigen::Vector3d>>
MarkerLabeller::MatchAcrossCameras(
    const std::vector<ViewLabels>& views, std::pair<size_t, int> named, int m,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  auto pixel_of = [&](size_t v, int p) { return PixelOf(views[v], p); };
  auto free_unlabelled = [&](size_t v, int p) {
    const int label = views[v].view->frame.points[p].marker_index;
    return !views[v].point_taken[p] &&
           (label == protocol::kUnlabeled ||
            (options_.name_on_client_merged && label == protocol::kMerged));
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
      if (!DropMergedLooking(tracks_[m], views, x, &h.points)) continue;
      h.cameras = static_cast<int>(h.points.size()) +
                  MergedConfirmations(views, m, x, h.points, v0, live_positions, &merged_centres);
      // The same 3D point found again from another of its views is not a rival: near it, or on
      // the same points (two noisy pairs of views can place it farther apart).
      std::sort(h.points.begin(), h.points.end());
      if (best.cameras > 0 && ((x - best.position_m).norm() < options_.min_marker_separation_m ||
                               h.points == best.points))
        continue;
      if (h.cameras > best.cameras) {
        second = std::move(best);
        best = std::move(h);
      } else if (h.cameras > second.cameras) {
        second = std::move(h);
      }
    }
  }
  // Along the named point's epipolar lines, the match the most cameras confirm, with no rival as
  // well confirmed elsewhere; at least three cameras in all, or two at known rigid distances.
  if (second.cameras == best.cameras) return std::nullopt;
  if (best.cameras < options_.min_views_to_name) {
    // Two cameras alone: where a first pass learnt how far the marker keeps from its neighbours.
    if (options_.two_view_naming_support <= 0 || best.points.size() < 2) return std::nullopt;
    const auto support = RigidSupport(tracks_[m], best.position_m, live_positions);
    if (!support || *support < options_.two_view_naming_support) return std::nullopt;
  }
  return std::make_pair(best.points, best.position_m);
}

}  // namespace mocap
