// MarkerLabeller::NameByBones, PoseBoneLengths, MirroredBoneLengths, OrphanCandidates,
// FindOrphans and ExclusiveOrphans (see MarkerLabellerOptions::name_by_bones, name_by_pose and
// name_by_mirror).
// Units: pixels (distorted image), metres; groups are counted by sequence number.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include "common/geometry/triangulation.h"
#include "server/reconstruction/marker_labeller.h"

namespace mocap {

namespace {

constexpr size_t kMaxOrphanCandidatesPerView = 8;

struct Unnamed {
  // How orphans are costed: by their mean distance to the live partners, or by how far those
  // distances are from known bone lengths (the pose's, the mirrored bones', or for a marker lost
  // long its own).
  enum class Cost { kDistance, kMirror, kPose, kOwn };
  int marker;
  std::vector<int> partners;                // its live bone partners
  std::vector<Eigen::Vector3d> partners_m;  // and their predicted positions
  Cost cost = Cost::kDistance;
  std::vector<double> lengths_m;  // per partner, the bone's length (kMirror, kPose)
  bool by_length() const { return cost != Cost::kDistance; }
  bool SameCosts(const Unnamed& o) const {
    return partners == o.partners && cost == o.cost && lengths_m == o.lengths_m;
  }
};

// By bone lengths: the mean difference between the distances from x to the partners and the
// lengths. Else the mean distance from x to the partners. Both +inf when a partner is beyond
// the longest bone.
double BoneCost(const Unnamed& u, const Eigen::Vector3d& x, double max_bone_length_m) {
  double sum = 0;
  for (size_t p = 0; p < u.partners_m.size(); ++p) {
    const double d = (x - u.partners_m[p]).norm();
    if (d > max_bone_length_m) return std::numeric_limits<double>::infinity();
    sum += u.by_length() ? std::abs(d - u.lengths_m[p]) : d;
  }
  return sum / static_cast<double>(u.partners_m.size());
}

// The orphan a row of costs has least, or nullopt when none is finite.
std::optional<size_t> Nearest(const std::vector<double>& row) {
  if (row.empty()) return std::nullopt;
  const size_t best = std::min_element(row.begin(), row.end()) - row.begin();
  if (!std::isfinite(row[best])) return std::nullopt;
  return best;
}

// Unnamed marker i's orphan when it is the mutual nearest: nearer to i's partners than any
// other orphan is, and nearer to them than to any other unnamed marker's costed the same way
// (`comparable`), both by `margin_m`.
std::optional<size_t> ClearestOrphan(const std::vector<std::vector<double>>& cost, size_t i,
                                     double margin_m,
                                     const std::function<bool(size_t, size_t)>& comparable) {
  const std::vector<double>& row = cost[i];
  const auto nearest = Nearest(row);
  if (!nearest) return std::nullopt;
  const size_t best = *nearest;
  for (size_t o = 0; o < row.size(); ++o)
    if (o != best && row[o] - row[best] < margin_m) return std::nullopt;
  for (size_t j = 0; j < cost.size(); ++j)
    if (j != i && comparable(i, j) && cost[j][best] - row[best] < margin_m) return std::nullopt;
  return best;
}

// Every unnamed marker's ClearestOrphan, by elimination: a marker that has decided no longer
// competes for the other orphans, and its orphan is no longer one to choose from (LTOE decided
// leaves LMT5 the other orphan near LHEE even when LMT5 fits its bone lengths worse than LTOE
// fits them). An orphan two markers costed in different ways both pick goes to neither.
std::vector<std::optional<size_t>> PickOrphans(
    std::vector<std::vector<double>> cost, const std::vector<Unnamed>& unnamed,
    const std::function<bool(size_t, size_t)>& comparable, double bones_margin_m,
    double length_margin_m) {
  constexpr double kTaken = std::numeric_limits<double>::infinity();
  std::vector<std::optional<size_t>> picks(unnamed.size());
  std::vector<bool> contested(cost.empty() ? 0 : cost[0].size(), false);
  for (bool decided_more = true; decided_more;) {
    decided_more = false;
    std::vector<std::optional<size_t>> round(unnamed.size());
    for (size_t i = 0; i < unnamed.size(); ++i) {
      if (picks[i]) continue;
      const double margin_m = unnamed[i].by_length() ? length_margin_m : bones_margin_m;
      round[i] = ClearestOrphan(cost, i, margin_m, comparable);
      if (round[i] && contested[*round[i]]) round[i].reset();
    }
    for (size_t i = 0; i < round.size(); ++i)
      for (size_t j = i + 1; j < round.size(); ++j)
        if (round[i] && round[i] == round[j]) contested[*round[i]] = true;
    for (size_t i = 0; i < round.size(); ++i) {
      if (!round[i] || contested[*round[i]]) continue;
      picks[i] = round[i];
      decided_more = true;
      for (size_t j = 0; j < cost.size(); ++j)
        if (j != i) cost[j][*picks[i]] = kTaken;
      std::fill(cost[i].begin(), cost[i].end(), kTaken);
    }
  }
  return picks;
}

// A marker lost long (Unplaced) is costed by the lengths it learnt of its bones, to the live
// partners it learnt one to (`learnt_length`, nullopt where not); with none, as a new one.
void KeepLearntBones(const std::function<std::optional<double>(int)>& learnt_length, Unnamed* u) {
  Unnamed kept{u->marker, {}, {}, Unnamed::Cost::kOwn, {}};
  for (size_t p = 0; p < u->partners.size(); ++p) {
    const auto length_m = learnt_length(u->partners[p]);
    if (!length_m) continue;
    kept.partners.push_back(u->partners[p]);
    kept.partners_m.push_back(u->partners_m[p]);
    kept.lengths_m.push_back(*length_m);
  }
  if (!kept.partners.empty()) *u = std::move(kept);
}

// Unnamed markers costed by distance to different partners that are nearest the same orphan
// (see MarkerLabellerOptions::mirror_contest_fit_m) take their mirrored lengths
// (`mirrored(u, rival)`: empty when not known yet, nullopt when they never can be while u and
// its rival are unnamed) where each then fits a different orphan within fit_m. Returns, per
// unnamed marker, whether it is in such a contest with a mirrored length not known yet.
std::vector<bool> CostContestsByMirror(
    const std::vector<Eigen::Vector3d>& orphans_m,
    const std::function<std::optional<std::vector<double>>(const Unnamed&, const Unnamed&)>&
        mirrored,
    double max_bone_length_m, double fit_m, std::vector<Unnamed>* unnamed,
    std::vector<std::vector<double>>* cost) {
  std::vector<bool> unknown(unnamed->size(), false);
  for (size_t i = 0; i < unnamed->size(); ++i) {
    const auto nearest = Nearest((*cost)[i]);  // a's row changes only as it stops competing
    for (size_t j = i + 1; j < unnamed->size() && nearest; ++j) {
      Unnamed &a = (*unnamed)[i], &b = (*unnamed)[j];
      if (a.by_length() || b.by_length() || a.partners == b.partners) continue;
      if (nearest != Nearest((*cost)[j])) continue;
      const auto lengths_a = mirrored(a, b), lengths_b = mirrored(b, a);
      if (!lengths_a || !lengths_b) continue;
      if (lengths_a->empty() || lengths_b->empty()) {
        unknown[i] = unknown[j] = true;
        continue;
      }
      Unnamed by_mirror_a = a, by_mirror_b = b;
      by_mirror_a.lengths_m = *lengths_a;
      by_mirror_b.lengths_m = *lengths_b;
      by_mirror_a.cost = by_mirror_b.cost = Unnamed::Cost::kMirror;
      std::vector<double> row_a, row_b;
      for (const Eigen::Vector3d& x : orphans_m) {
        row_a.push_back(BoneCost(by_mirror_a, x, max_bone_length_m));
        row_b.push_back(BoneCost(by_mirror_b, x, max_bone_length_m));
      }
      const auto fit_a = Nearest(row_a), fit_b = Nearest(row_b);
      if (!fit_a || !fit_b || fit_a == fit_b || row_a[*fit_a] > fit_m || row_b[*fit_b] > fit_m)
        continue;
      a = std::move(by_mirror_a);
      b = std::move(by_mirror_b);
      (*cost)[i] = std::move(row_a);
      (*cost)[j] = std::move(row_b);
    }
  }
  return unknown;
}

}  // namespace

void MarkerLabeller::NameByBones(std::vector<ViewLabels>* views, uint64_t sequence,
                                 int marker_count) {
  if (pending_names_.size() < static_cast<size_t>(marker_count))
    pending_names_.resize(marker_count);
  std::vector<std::optional<Eigen::Vector3d>> live_positions(marker_count);
  for (int m = 0; m < marker_count; ++m)
    if (IsLive(tracks_[m], sequence)) live_positions[m] = Predict(tracks_[m], sequence);
  // The markers no camera named this group, with at least one live bone partner.
  std::vector<Unnamed> unnamed;
  for (int m = 0; m < marker_count; ++m) {
    if (!Unplaced(tracks_[m], sequence)) continue;
    const bool lost_long = tracks_[m].ever_measured;
    if (std::any_of(views->begin(), views->end(),
                    [&](const ViewLabels& v) { return v.marker_taken[m]; }))
      continue;
    Unnamed u{m, {}, {}};
    u.partners_m = LiveBonePartners(m, sequence, &u.partners);
    if (u.partners_m.empty()) {
      pending_names_[m].groups = 0;
      continue;
    }
    if (lost_long) KeepLearntBones([&](int p) { return LearntBoneLength(m, p); }, &u);
    if (u.cost != Unnamed::Cost::kOwn) {
      u.lengths_m = PoseBoneLengths(m, u.partners);
      if (!u.lengths_m.empty()) u.cost = Unnamed::Cost::kPose;
    }
    unnamed.push_back(std::move(u));
  }
  // Twins (the same live partners) are costed by their mirrored bones when both have them.
  if (options_.name_by_mirror) {
    for (Unnamed& u : unnamed) {
      if (u.by_length()) continue;
      const bool twin = std::any_of(unnamed.begin(), unnamed.end(), [&](const Unnamed& other) {
        return &other != &u && other.partners == u.partners;
      });
      if (!twin) continue;
      u.lengths_m = MirroredBoneLengths(u.marker, u.partners);
      if (!u.lengths_m.empty()) u.cost = Unnamed::Cost::kMirror;
    }
  }
  // Two unnamed markers with the same live partners and no mirrored bones to tell them apart
  // (LTOE and LMT5 off LHEE, before the right foot's bones are known) have the same costs, and
  // ClearestOrphan never decides for either: when every unnamed marker has such a twin, the
  // orphan search (pairs of views triangulated every group) would be wasted.
  const auto has_twin = [&](const Unnamed& u) {
    return std::any_of(unnamed.begin(), unnamed.end(),
                       [&](const Unnamed& other) { return &other != &u && other.SameCosts(u); });
  };
  if (std::all_of(unnamed.begin(), unnamed.end(), has_twin)) return;
  std::vector<Eigen::Vector3d> partners_m;
  for (const Unnamed& u : unnamed)
    partners_m.insert(partners_m.end(), u.partners_m.begin(), u.partners_m.end());
  const auto candidates = OrphanCandidates(*views, partners_m);
  const std::vector<Orphan> orphans = FindOrphans(*views, sequence, candidates, live_positions);
  std::vector<std::vector<double>> cost(unnamed.size(), std::vector<double>(orphans.size()));
  for (size_t i = 0; i < unnamed.size(); ++i)
    for (size_t o = 0; o < orphans.size(); ++o)
      cost[i][o] = BoneCost(unnamed[i], orphans[o].position_m, options_.max_bone_length_m);
  if (options_.name_by_mirror && options_.mirror_contest_fit_m > 0) {
    std::vector<Eigen::Vector3d> orphans_m;
    for (const Orphan& orphan : orphans) orphans_m.push_back(orphan.position_m);
    const auto mirrored = [&](const Unnamed& u, const Unnamed& rival) {
      return ContestMirroredLengths(u.marker, u.partners, rival.marker);
    };
    const std::vector<bool> unknown =
        CostContestsByMirror(orphans_m, mirrored, options_.max_bone_length_m,
                             options_.mirror_contest_fit_m, &unnamed, &cost);
    for (size_t i = 0; i < unnamed.size(); ++i) {
      PendingName& pending = pending_names_[unnamed[i].marker];
      if (unknown[i] && pending.contested_groups++ < options_.mirror_contest_wait_groups)
        std::fill(cost[i].begin(), cost[i].end(), std::numeric_limits<double>::infinity());
    }
  }
  const auto comparable = [&](size_t i, size_t j) {
    return unnamed[i].by_length() == unnamed[j].by_length();
  };
  const std::vector<std::optional<size_t>> picks = PickOrphans(
      cost, unnamed, comparable, options_.name_by_bones_margin_m, options_.name_by_length_margin_m);
  for (size_t i = 0; i < unnamed.size(); ++i) {
    PendingName& pending = pending_names_[unnamed[i].marker];
    auto best = picks[i];
    if (best && unnamed[i].cost == Unnamed::Cost::kOwn &&
        cost[i][*best] > options_.bone_tolerance_m)
      best.reset();       // not where its bones say
    if (!best) continue;  // undecided: neither for nor against
    const Orphan& orphan = orphans[*best];
    const double gap = static_cast<double>(sequence - pending.sequence);
    const bool continues =
        pending.groups > 0 && gap <= options_.max_coast_groups &&
        (orphan.position_m - pending.position_m).norm() <= options_.max_jump_m * gap;
    if (!continues) pending.chain.clear();
    if (continues && pending.clean)
      pending.chain.push_back({pending.sequence, unnamed[i].marker, pending.position_m});
    pending.groups = continues ? pending.groups + 1 : 1;
    pending.position_m = orphan.position_m;
    pending.sequence = sequence;
    pending.clean = static_cast<int>(orphan.points.size()) >= options_.min_views_to_name &&
                    orphan.rms_px <= std::max(options_.earlier_max_rms_ratio * typical_rms_px_,
                                              options_.earlier_min_rms_px);
    if (pending.groups < options_.name_by_bones_groups) continue;
    const int m = unnamed[i].marker;
    const auto taken = [&](const std::pair<size_t, int>& vp) {
      return (*views)[vp.first].point_taken[vp.second];
    };
    if (std::any_of(orphan.points.begin(), orphan.points.end(), taken)) continue;
    int name = m;  // the orphan's
    if (const int n = LiveMarkerInPlaceOf(m, orphan.position_m, sequence, live_positions); n >= 0) {
      GiveName(views, n, m);
      name = n;
      for (EarlierMeasurement& earlier : pending.chain) earlier.marker = n;
    }
    for (const auto& [v, p] : orphan.points) {
      ViewLabels& view = (*views)[v];
      view.label[p] = name;
      view.point_taken[p] = true;
      view.marker_taken[name] = true;
    }
    earlier_.insert(earlier_.end(), pending.chain.begin(), pending.chain.end());
    pending.groups = 0;
    pending.chain.clear();
  }
}

int MarkerLabeller::LiveMarkerInPlaceOf(
    int m, const Eigen::Vector3d& orphan_m, uint64_t sequence,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  if (options_.name_exchange_min_gain_m <= 0) return -1;
  // The mean distance from x to marker `of`'s live bone partners but `but`; nullopt: none.
  const auto mean_distance = [&](const Eigen::Vector3d& x, int of,
                                 int but) -> std::optional<double> {
    std::vector<int> partners;
    const std::vector<Eigen::Vector3d> partners_m = LiveBonePartners(of, sequence, &partners);
    double sum = 0;
    int count = 0;
    for (size_t p = 0; p < partners.size(); ++p) {
      if (partners[p] == but) continue;
      sum += (x - partners_m[p]).norm();
      ++count;
    }
    if (count == 0) return std::nullopt;
    return sum / count;
  };
  int best = -1;
  double best_gain_m = options_.name_exchange_min_gain_m;
  for (int n = 0; n < static_cast<int>(live_positions.size()); ++n) {
    if (n == m || !live_positions[n]) continue;
    const Eigen::Vector3d& x_n = *live_positions[n];
    if ((x_n - orphan_m).norm() > options_.max_bone_length_m) continue;
    const auto orphan_to_m = mean_distance(orphan_m, m, n), n_to_n = mean_distance(x_n, n, m);
    const auto n_to_m = mean_distance(x_n, m, n), orphan_to_n = mean_distance(orphan_m, n, m);
    if (!orphan_to_m || !n_to_n || !n_to_m || !orphan_to_n) continue;
    const double gain_m = *orphan_to_m + *n_to_n - *n_to_m - *orphan_to_n;
    if (gain_m >= best_gain_m) best_gain_m = gain_m, best = n;
  }
  return best;
}

void MarkerLabeller::GiveName(std::vector<ViewLabels>* views, int n, int m) {
  for (ViewLabels& view : *views) {
    for (int& label : view.label)
      if (label == n) label = m;
    view.marker_taken[m] = view.marker_taken[n];
    view.marker_taken[n] = false;
  }
  std::swap(tracks_[m], tracks_[n]);
  tracks_[m].segment = ++segments_started_;
  const size_t a = static_cast<size_t>(m), b = static_cast<size_t>(n);
  for (size_t k = 0; k < pair_stride_; ++k) {
    if (k == a || k == b) continue;
    for (auto [from, to] : {std::pair{PairIndex(a, k), PairIndex(b, k)},
                            std::pair{PairIndex(k, a), PairIndex(k, b)}}) {
      const bool bone_from = pair_distances_[from].bone, bone_to = pair_distances_[to].bone;
      std::swap(pair_distances_[from], pair_distances_[to]);
      pair_distances_[from].bone = bone_from;  // a bone is the names', not the track's
      pair_distances_[to].bone = bone_to;
    }
  }
  if (b < pending_names_.size()) pending_names_[b] = PendingName{};
}

std::vector<double> MarkerLabeller::PoseBoneLengths(size_t m,
                                                    const std::vector<int>& partners) const {
  if (!options_.name_by_pose) return {};
  std::vector<double> lengths_m;
  for (const int p : partners) {
    const auto length_m = PoseDistanceM(pose_m_, static_cast<int>(m), p);
    if (!length_m) return {};
    lengths_m.push_back(*length_m);
  }
  return lengths_m;
}

std::optional<double> MarkerLabeller::LearntBoneLength(size_t m, int p) const {
  if (m >= pair_stride_ || p < 0 || static_cast<size_t>(p) >= pair_stride_) return std::nullopt;
  const PairDistance& pair = pair_distances_[PairIndex(m, static_cast<size_t>(p))];
  if (!KnownBone(pair)) return std::nullopt;
  return pair.mean_m;
}

int MarkerLabeller::MirrorImage(int m) const {
  return m >= 0 && static_cast<size_t>(m) < mirror_.size() && mirror_[m] >= 0 ? mirror_[m] : m;
}

std::optional<std::vector<double>> MarkerLabeller::ContestMirroredLengths(
    int m, const std::vector<int>& partners, int rival) const {
  const int image = MirrorImage(m);
  if (image == m || image == rival) return std::nullopt;
  for (const int p : partners)
    if (MirrorImage(p) == m || MirrorImage(p) == rival) return std::nullopt;
  return MirroredBoneLengths(static_cast<size_t>(m), partners, /*known_bones_suffice=*/true);
}

std::vector<double> MarkerLabeller::MirroredBoneLengths(size_t m, const std::vector<int>& partners,
                                                        bool known_bones_suffice) const {
  if (m >= mirror_.size() || mirror_[m] < 0) return {};
  const size_t m_mirror = static_cast<size_t>(mirror_[m]);
  std::vector<double> lengths_m;
  for (const int p : partners) {
    const int p_mirror = MirrorImage(p);
    if (m_mirror >= pair_stride_ || static_cast<size_t>(p_mirror) >= pair_stride_) return {};
    const PairDistance& pair = pair_distances_[PairIndex(m_mirror, p_mirror)];
    if (!(known_bones_suffice ? KnownBone(pair) : SteadyLength(pair))) return {};
    lengths_m.push_back(pair.mean_m);
  }
  return lengths_m;
}

std::vector<std::vector<int>> MarkerLabeller::OrphanCandidates(
    const std::vector<ViewLabels>& views, const std::vector<Eigen::Vector3d>& partners_m) const {
  std::vector<std::vector<int>> candidates(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    const ViewLabels& view = views[v];
    std::vector<std::pair<Eigen::Vector2d, double>> reach;  // partner's pixel, a bone in pixels
    for (const Eigen::Vector3d& partner : partners_m) {
      const auto pixel = view.camera->ProjectToPixel(partner);
      const double depth_m = view.camera->PointInCam(partner).z();
      if (pixel && depth_m > 0)
        reach.push_back(
            {*pixel, options_.max_bone_length_m * view.camera->intrinsics.fx / depth_m});
    }
    const auto& points = view.view->frame.points;
    std::vector<std::pair<double, int>> by_distance;
    for (size_t p = 0; p < points.size(); ++p) {
      if (view.point_taken[p] || points[p].marker_index != protocol::kUnlabeled) continue;
      const Eigen::Vector2d at(points[p].x, points[p].y);
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& [pixel, reach_px] : reach) {
        const double d = (at - pixel).norm();
        if (d <= reach_px) nearest = std::min(nearest, d);
      }
      if (std::isfinite(nearest)) by_distance.push_back({nearest, static_cast<int>(p)});
    }
    candidates[v] = NearestPoints(std::move(by_distance), kMaxOrphanCandidatesPerView);
  }
  return candidates;
}

std::vector<MarkerLabeller::Orphan> MarkerLabeller::FindOrphans(
    const std::vector<ViewLabels>& views, uint64_t sequence,
    const std::vector<std::vector<int>>& candidates,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  auto where_a_marker_is = [&](const Eigen::Vector3d& x) {
    for (const auto& live : live_positions)
      if (live && (x - *live).norm() < options_.min_marker_separation_m) return true;
    for (const Track& track : tracks_) {  // a lost marker is searched for there (Reacquire)
      if (!track.ever_measured || IsLive(track, sequence)) continue;
      const double since = static_cast<double>(sequence - track.sequence);
      if (since > options_.max_extrapolation_groups) continue;
      if ((x - track.position_m).norm() <= ReacquireRadius(since)) return true;
    }
    return false;
  };
  const std::vector<size_t> pair_views = PairViews(candidates);
  auto pixel_of = [&](size_t v, int p) { return PixelOf(views[v], p); };
  std::vector<Orphan> orphans;
  MergedCentres merged_centres;
  for (size_t i = 0; i < pair_views.size(); ++i) {
    for (size_t j = i + 1; j < pair_views.size(); ++j) {
      const size_t a = pair_views[i], b = pair_views[j];
      for (const int pa : candidates[a]) {
        for (const int pb : candidates[b]) {
          const auto pair = TriangulateDlt(
              {{views[a].camera, pixel_of(a, pa)}, {views[b].camera, pixel_of(b, pb)}});
          if (!pair || pair->rms_reprojection_error_px > options_.reacquire_inlier_px) continue;
          const Eigen::Vector3d& x = pair->point_in_world;
          if (where_a_marker_is(x)) continue;
          Orphan orphan{{{a, pa}, {b, pb}}, x};
          AddSupport(views, candidates, x, &orphan.points);
          if (!DropMergedLooking(Track{}, views, x, &orphan.points)) continue;
          // As for a named marker (MatchAcrossCameras), merged blobs it fits in confirm it.
          constexpr int kNoMarkerYet = -1;
          const int cameras = static_cast<int>(orphan.points.size()) +
                              MergedConfirmations(views, kNoMarkerYet, x, orphan.points,
                                                  views.size(), live_positions, &merged_centres);
          if (cameras < options_.min_views_to_name) continue;
          // The same point found again from another pair of its views: the better supported.
          auto same = std::find_if(orphans.begin(), orphans.end(), [&](const Orphan& o) {
            return (o.position_m - x).norm() < options_.min_marker_separation_m;
          });
          if (same == orphans.end()) {
            orphans.push_back(std::move(orphan));
          } else if (orphan.points.size() > same->points.size()) {
            *same = std::move(orphan);
          }
        }
      }
    }
  }
  return ExclusiveOrphans(views, std::move(orphans));
}

std::vector<MarkerLabeller::Orphan> MarkerLabeller::ExclusiveOrphans(
    const std::vector<ViewLabels>& views, std::vector<Orphan> orphans) const {
  for (Orphan& orphan : orphans) {
    std::vector<Observation> observations;
    for (const auto& [v, p] : orphan.points)
      observations.push_back({views[v].camera, PixelOf(views[v], p)});
    const auto fit = TriangulateDlt(observations);
    orphan.rms_px = fit ? fit->rms_reprojection_error_px : std::numeric_limits<double>::infinity();
  }
  std::stable_sort(orphans.begin(), orphans.end(), [](const Orphan& a, const Orphan& b) {
    if (a.points.size() != b.points.size()) return a.points.size() > b.points.size();
    return a.rms_px < b.rms_px;
  });
  std::vector<Orphan> kept;
  std::vector<std::pair<size_t, int>> used;
  for (Orphan& orphan : orphans) {
    const auto shared = std::count_if(
        orphan.points.begin(), orphan.points.end(),
        [&](const auto& vp) { return std::find(used.begin(), used.end(), vp) != used.end(); });
    if (shared >= 2) continue;
    used.insert(used.end(), orphan.points.begin(), orphan.points.end());
    kept.push_back(std::move(orphan));
  }
  return kept;
}

}  // namespace mocap
