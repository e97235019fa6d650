// MarkerLabeller::Reacquire and its hypotheses: lost markers found again on unclaimed points (see
// marker_labeller.h). Units: pixels (distorted image), metres; groups are counted by sequence
// number.
#include <algorithm>
#include <cmath>

#include "common/geometry/triangulation.h"
#include "server/reconstruction/marker_labeller.h"

namespace mocap {

void MarkerLabeller::Reacquire(std::vector<ViewLabels>* views, uint64_t sequence,
                               int marker_count) {
  std::vector<int> lost;
  std::vector<std::optional<Eigen::Vector3d>> live_positions(marker_count);
  for (int m = 0; m < marker_count; ++m) {
    // A live track whose velocity is not known yet is not where its prediction says (a foot
    // moves 40 mm a group): it neither supports nor refuses a hypothesis by its distance.
    if (IsLive(tracks_[m], sequence)) {
      if (tracks_[m].velocity_known) live_positions[m] = Predict(tracks_[m], sequence);
    } else if (tracks_[m].ever_measured) {
      lost.push_back(m);
    }
  }
  // Live tracks that cannot be measured in this group are searched for too (search_starved).
  std::vector<std::vector<std::pair<size_t, int>>> released(marker_count);
  if (options_.search_starved) ReleaseStarved(views, sequence, marker_count, &lost, &released);
  // Every lost marker's best hypothesis on the unclaimed points; the most confirmed and then
  // the best fitting (distance relative to how far it may have gone) is accepted first, its
  // points removed, and the others are searched again, until none is left.
  // A marker's hypothesis is searched again only when one of its points was taken; otherwise
  // it is only re-checked against the markers accepted since (cheap).
  std::vector<PairTriangulations::ViewPoints> view_points;
  for (const ViewLabels& view : *views)
    view_points.push_back({view.camera, &view.view->frame.points});
  PairTriangulations pairs(std::move(view_points), options_.reacquire_inlier_px);
  std::vector<bool> done(marker_count, false);
  std::vector<bool> searching(marker_count, false);  // lost, not found yet
  for (int m : lost) searching[m] = true;
  std::vector<std::optional<Reacquisition>> cached(marker_count);
  std::vector<bool> stale(marker_count, true);
  while (true) {
    int best_marker = -1;
    for (int m : lost) {
      if (done[m]) continue;
      if (stale[m]) {
        cached[m] =
            BestReacquisition(*views, tracks_[m], sequence, live_positions, searching, &pairs);
        stale[m] = false;
      } else if (cached[m]) {
        const auto support = RigidSupport(tracks_[m], cached[m]->position_m, live_positions);
        if (support) cached[m]->rigid_support = *support;
        if (!support || !Plausible(*cached[m])) stale[m] = true;
        if (stale[m]) {
          cached[m] =
              BestReacquisition(*views, tracks_[m], sequence, live_positions, searching, &pairs);
          stale[m] = false;
        }
      }
      if (!cached[m]) {
        done[m] = true;  // nothing now; taking points away will not make one appear
        continue;
      }
      if (best_marker < 0 || cached[m]->Better(*cached[best_marker], options_.same_distance_m))
        best_marker = m;
    }
    if (best_marker < 0) break;
    const Reacquisition best = *cached[best_marker];
    for (const auto& [v, p] : best.points) {
      ViewLabels& view = (*views)[v];
      view.label[p] = best_marker;
      view.point_taken[p] = true;
      view.marker_taken[best_marker] = true;
    }
    live_positions[best_marker] = best.position_m;
    done[best_marker] = true;
    searching[best_marker] = false;
    released[best_marker].clear();
    for (int m : lost) {  // hypotheses that used a point just taken must be searched again
      if (done[m] || !cached[m]) continue;
      for (const auto& vp : cached[m]->points)
        if ((*views)[vp.first].point_taken[vp.second]) stale[m] = true;
    }
  }
  // Not found elsewhere: a starved track keeps the points it claimed, where still free.
  for (int m = 0; m < marker_count; ++m) {
    for (const auto& [v, p] : released[m]) {
      ViewLabels& view = (*views)[v];
      if (view.point_taken[p] || view.marker_taken[m]) continue;
      view.label[p] = m;
      view.point_taken[p] = true;
      view.marker_taken[m] = true;
    }
  }
}

void MarkerLabeller::ReleaseStarved(std::vector<ViewLabels>* views, uint64_t sequence,
                                    int marker_count, std::vector<int>* lost,
                                    std::vector<std::vector<std::pair<size_t, int>>>* released) {
  std::vector<bool> merged(marker_count, false);
  for (const MergedBlob& blob : merged_blobs_)
    for (int m : blob.markers)
      if (m >= 0 && m < marker_count) merged[m] = true;
  std::vector<std::vector<std::pair<size_t, int>>> claimed(marker_count), large(marker_count);
  for (size_t v = 0; v < views->size(); ++v) {
    const ViewLabels& view = (*views)[v];
    for (size_t p = 0; p < view.label.size(); ++p) {
      const int m = view.label[p];
      if (m >= 0 && m < marker_count) claimed[m].push_back({v, static_cast<int>(p)});
      const int l = view.large_for[p];
      if (l >= 0 && l < marker_count) large[l].push_back({v, static_cast<int>(p)});
    }
  }
  for (int m = 0; m < marker_count; ++m) {
    if (merged[m] || !IsLive(tracks_[m], sequence)) continue;
    std::vector<std::pair<size_t, int>> kept = claimed[m];
    if (claimed[m].size() == 2 && large[m].empty()) {
      const auto far = FartherOfTwoViews(*views, m, sequence);
      if (!far) continue;
      kept.erase(kept.begin() + *far);
    } else if (claimed[m].size() >= 2) {
      continue;
    } else if (!claimed[m].empty() && claimed[m].size() + large[m].size() >= 2) {
      for (const auto& [v, p] : large[m]) (*views)[v].label[p] = m;
      continue;
    }
    for (const auto& [v, p] : claimed[m]) {
      ViewLabels& view = (*views)[v];
      view.label[p] = protocol::kUnlabeled;
      view.point_taken[p] = false;
      view.marker_taken[m] = false;
    }
    (*released)[m] = kept;
    lost->push_back(m);
  }
}

std::optional<size_t> MarkerLabeller::FartherOfTwoViews(const std::vector<ViewLabels>& views, int m,
                                                        uint64_t sequence) const {
  if (options_.two_view_recheck_px <= 0) return std::nullopt;
  const Track& track = tracks_[m];
  const Eigen::Vector3d predicted_m = Predict(track, sequence);
  std::vector<double> offsets_px;
  for (const ViewLabels& view : views) {
    for (size_t p = 0; p < view.label.size(); ++p) {
      if (view.label[p] != m) continue;
      const auto pixel = view.camera->ProjectToPixel(predicted_m);
      if (!pixel) return std::nullopt;
      offsets_px.push_back((PixelOf(view, static_cast<int>(p)) - *pixel).norm());
    }
  }
  if (offsets_px.size() != 2) return std::nullopt;
  const size_t farther = offsets_px[1] > offsets_px[0] ? 1 : 0;
  if (offsets_px[farther] <= options_.two_view_recheck_px) return std::nullopt;
  // Both far: the prediction is off, not one of the points.
  if (offsets_px[1 - farther] > options_.two_view_recheck_near_px) return std::nullopt;
  // Only where two views can be found again: with rigid partners to confirm them.
  int partners = 0;
  for (size_t n = 0; n < tracks_.size(); ++n) {
    if (static_cast<int>(n) == m || !IsLive(tracks_[n], sequence)) continue;
    if (PairFits(m, n, (Predict(tracks_[n], sequence) - predicted_m).norm()).has_value())
      ++partners;
  }
  if (partners < options_.min_rigid_support) return std::nullopt;
  return farther;
}

bool MarkerLabeller::Plausible(const Reacquisition& r) const {
  const bool two_views = r.points.size() < 3;
  const bool far = r.fit > options_.far_fit && !r.motion_unknown;
  if (two_views && (far || (r.fit > options_.two_view_far_fit && !r.motion_unknown))) return false;
  if (two_views || far) return r.rigid_support >= options_.min_rigid_support;
  return true;
}

bool MarkerLabeller::Reacquisition::Better(const Reacquisition& other,
                                           double same_distance_m) const {
  // Nearest to where the marker should be first: two lost neighbours then each take their own
  // blob (a greedy approximation of the assignment with the smallest total distance). Nearly
  // as near (relatively, and in metres): the one more cameras confirm.
  // Before all that, one live rigid partners confirm beats one that none could check: in the
  // CMU walk (auto-labelled live, 0.2 px, 20% dropout, seed 161) LTOE, its partners lost too,
  // took lost LHEE's blobs at frame 43 (fit 0.31 against LHEE's 0.35 with 3 partners), and LHEE
  // was named nowhere for the rest of the take (34.3 mm RMS; 8.2 mm now).
  constexpr double kSameFit = 0.05;
  if ((rigid_support > 0) != (other.rigid_support > 0)) return rigid_support > 0;
  if (std::abs(fit - other.fit) > kSameFit ||
      std::abs(distance_m - other.distance_m) > same_distance_m)
    return fit < other.fit;
  if (points.size() != other.points.size()) return points.size() > other.points.size();
  return fit < other.fit;
}

std::optional<MarkerLabeller::Reacquisition> MarkerLabeller::BestReacquisition(
    const std::vector<ViewLabels>& views, const Track& track, uint64_t sequence,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions,
    const std::vector<bool>& searching, PairTriangulations* pairs) const {
  // Where the marker can be: near the segment from its last position to where its last velocity
  // would have carried it (it kept moving, or it stopped), within a radius growing with time.
  const double since = static_cast<double>(sequence - track.sequence);
  const double radius_m = ReacquireRadius(since);
  const Eigen::Vector3d from_m = track.position_m;
  const Eigen::Vector3d to_m = PathEnd(track, sequence);
  // Unclaimed points of each camera that could be this marker.
  std::vector<std::vector<int>> near(views.size());
  const int m = static_cast<int>(&track - tracks_.data());
  int cameras_with_points = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewLabels& view = views[v];
    if (view.marker_taken[m]) continue;
    const auto a = view.camera->ProjectToPixel(from_m);
    const auto b = view.camera->ProjectToPixel(to_m);
    if (!a || !b) continue;
    const double depth = view.camera->PointInCam(from_m).z();
    const double radius_px = radius_m * view.camera->intrinsics.fx / depth + options_.gate_px;
    const Eigen::Vector2d ab = *b - *a;
    const auto& points = view.view->frame.points;
    std::vector<std::pair<double, int>> by_distance;
    for (size_t p = 0; p < points.size(); ++p) {
      if (view.point_taken[p]) continue;
      if (options_.respect_client_labels_of_unplaced && ClientNamedUnplaced(points[p], m, sequence))
        continue;
      const Eigen::Vector2d at(points[p].x, points[p].y);
      const double s =
          ab.squaredNorm() > 0 ? std::clamp((at - *a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const double d = (at - (*a + s * ab)).norm();
      if (d <= radius_px) by_distance.push_back({d, static_cast<int>(p)});
    }
    // The nearest few only: the cost of the pair search below grows with their square.
    near[v] = NearestPoints(std::move(by_distance), kMaxCandidatesPerView);
    cameras_with_points += !near[v].empty();
  }
  if (cameras_with_points < 2) return std::nullopt;
  const std::vector<size_t> pair_views = PairViews(near);
  std::optional<Reacquisition> best;
  for (size_t i = 0; i < pair_views.size(); ++i) {
    for (size_t j = i + 1; j < pair_views.size(); ++j) {
      const size_t a = pair_views[i], b = pair_views[j];
      for (int pa : near[a]) {
        for (int pb : near[b]) {
          const auto pair = pairs->Get(a, pa, b, pb);  // within reacquire_inlier_px
          if (!pair) continue;
          const Eigen::Vector3d& x = *pair;
          const double distance = PathDistance(track, sequence, x);
          if (distance > radius_m) continue;
          const auto rigid_support = RigidSupport(track, x, live_positions);
          if (!rigid_support) continue;
          // Support: the nearest unclaimed point of every other camera within the inlier bound.
          Reacquisition r{{{a, pa}, {b, pb}}, x,       distance / radius_m, !track.velocity_known,
                          *rigid_support,     distance};
          AddSupport(views, near, x, &r.points);
          if (!DropMergedLooking(track, views, x, &r.points)) continue;
          if (!Plausible(r)) continue;
          if (options_.far_needs_best_fit && r.fit > options_.far_fit && !r.motion_unknown &&
              AnotherLostMarkerFitsBetter(r, m, sequence, live_positions, searching, pairs))
            continue;
          if (!best || r.Better(*best, options_.same_distance_m)) best = std::move(r);
        }
      }
    }
  }
  return best;
}

Eigen::Vector3d MarkerLabeller::PathEnd(const Track& track, uint64_t sequence) const {
  const double since = static_cast<double>(sequence - track.sequence);
  return track.position_m +
         std::min(since, static_cast<double>(options_.max_extrapolation_groups)) *
             track.velocity_m_per_group;
}

double MarkerLabeller::PathDistance(const Track& track, uint64_t sequence,
                                    const Eigen::Vector3d& x) const {
  const Eigen::Vector3d& from_m = track.position_m;
  const Eigen::Vector3d d = PathEnd(track, sequence) - from_m;
  const double s =
      d.squaredNorm() > 0 ? std::clamp((x - from_m).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (x - (from_m + s * d)).norm();
}

bool MarkerLabeller::AnotherLostMarkerFitsBetter(
    const Reacquisition& r, int m, uint64_t sequence,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions,
    const std::vector<bool>& searching, PairTriangulations* pairs) const {
  for (size_t n = 0; n < tracks_.size() && n < searching.size(); ++n) {
    const Track& other = tracks_[n];
    if (static_cast<int>(n) == m || !searching[n] || !other.velocity_known) continue;
    if (Unplaced(other, sequence)) continue;
    const double radius_m = ReacquireRadius(static_cast<double>(sequence - other.sequence));
    for (size_t i = 0; i < r.points.size(); ++i) {
      for (size_t j = i + 1; j < r.points.size(); ++j) {
        const auto& [a, pa] = r.points[i];
        const auto& [b, pb] = r.points[j];
        const auto x = pairs->Get(a, pa, b, pb);
        if (!x || PathDistance(other, sequence, *x) / radius_m >= r.fit) continue;
        if (RigidSupport(other, *x, live_positions)) return true;
      }
    }
  }
  return false;
}

bool MarkerLabeller::ClientNamedUnplaced(const protocol::Point2D& point, int m,
                                         uint64_t sequence) const {
  const int label = point.marker_index;
  return label >= 0 && label != m && static_cast<size_t>(label) < tracks_.size() &&
         Unplaced(tracks_[label], sequence);
}

std::optional<int> MarkerLabeller::RigidSupport(
    const Track& track, const Eigen::Vector3d& x,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  const size_t m = static_cast<size_t>(&track - tracks_.data());
  for (size_t n = 0; n < live_positions.size(); ++n) {  // on a live marker: its leftover blobs
    if (n != m && live_positions[n] &&
        (x - *live_positions[n]).norm() < options_.min_marker_separation_m)
      return std::nullopt;
  }
  if (NearerTwinsBones(m, x, live_positions)) return std::nullopt;
  // At the distance it always had from the live markers it moves rigidly with (its limb).
  int support = 0;
  for (size_t n = 0; n < live_positions.size(); ++n) {
    if (n == m || !live_positions[n]) continue;
    const auto fits = PairFits(m, n, (x - *live_positions[n]).norm());
    if (!fits) continue;
    if (!*fits) return std::nullopt;
    ++support;
  }
  return support;
}

bool MarkerLabeller::NearerTwinsBones(
    size_t m, const Eigen::Vector3d& x,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  if (options_.twin_reacquire_gain_m <= 0) return false;
  for (const TwinCheck& twins : twin_checks_) {
    if (twins.a != static_cast<int>(m) && twins.b != static_cast<int>(m)) continue;
    const size_t twin = static_cast<size_t>(twins.a == static_cast<int>(m) ? twins.b : twins.a);
    if (twin < live_positions.size() && live_positions[twin]) continue;
    for (const auto& shared : twins.partners) {
      const int p = shared.first;
      if (static_cast<size_t>(p) >= live_positions.size() || !live_positions[p]) continue;
      const auto own = LearntBoneLength(m, p), twins_own = LearntBoneLength(twin, p);
      if (!own || !twins_own) continue;
      const double d = (x - *live_positions[p]).norm();
      if (std::abs(d - *twins_own) + options_.twin_reacquire_gain_m < std::abs(d - *own))
        return true;
    }
  }
  return false;
}

}  // namespace mocap
