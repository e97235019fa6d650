#include "server/reconstruction/marker_labeller.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "server/reconstruction/blob_size.h"
#include "server/reconstruction/centroid_noise.h"

namespace mocap {
namespace {

struct Candidate {
  double distance_px;
  int marker;
  int point;
};

}  // namespace

void MarkerLabeller::Relabel(Group* group, const std::vector<const Camera*>& cameras_by_slot,
                             int marker_count, const std::vector<bool>& distrusted) {
  if (static_cast<int>(tracks_.size()) < marker_count) tracks_.resize(marker_count);
  distrusted_ = distrusted;
  distrusted_.resize(tracks_.size(), false);
  merged_blobs_.clear();
  earlier_.clear();
  if (relabelled_sequence_ == group->sequence) {
    pending_names_ = pending_at_group_start_;
  } else {
    pending_at_group_start_ = pending_names_;
    relabelled_sequence_ = group->sequence;
  }
  std::vector<ViewLabels> views;
  for (View& view : group->views) {
    const int slot = view.camera_slot;
    if (slot < 0 || slot >= static_cast<int>(cameras_by_slot.size())) continue;
    if (cameras_by_slot[slot] == nullptr) continue;
    views.push_back(
        LabelByLiveTracks(&view, *cameras_by_slot[slot], group->sequence, marker_count));
  }
  Reacquire(&views, group->sequence, marker_count);
  LabelNewMarkers(&views, group->sequence, marker_count);
  NameByRigidPartners(&views, group->sequence, marker_count);
  if (options_.name_by_bones) NameByBones(&views, group->sequence, marker_count);
  for (ViewLabels& v : views) {
    for (size_t p = 0; p < v.label.size(); ++p) v.view->frame.points[p].marker_index = v.label[p];
  }
}

double MarkerLabeller::DiscAreaPx(double blob_area_px) const {
  const double radius_px = DiscRadiusPx(blob_area_px, options_.blob_edge_px);
  return radius_px > 0 ? M_PI * radius_px * radius_px : 0.0;
}

double MarkerLabeller::BlobAreaPx(double disc_area_px) const {
  return BlobAreaOfDiscPx(std::sqrt(std::max(0.0, disc_area_px) / M_PI), options_.blob_edge_px);
}

double MarkerLabeller::ExpectedBlobAreaPx(float size, double depth_m, double focal_px) const {
  return BlobAreaPx(size * std::pow(focal_px / depth_m, 2));
}

float MarkerLabeller::SizeOf(double blob_area_px, double depth_m, double focal_px) const {
  return static_cast<float>(DiscAreaPx(blob_area_px) * std::pow(depth_m / focal_px, 2));
}

bool MarkerLabeller::LooksMerged(const Track& track, double blob_area_px, double depth_m,
                                 double focal_px, std::optional<double> ratio) const {
  const double merge_ratio = ratio.value_or(options_.merge_area_ratio);
  if (track.usual_size > 0)
    return blob_area_px > merge_ratio * ExpectedBlobAreaPx(track.usual_size, depth_m, focal_px);
  constexpr size_t kProvisionalSamples = 3;
  if (track.size_samples.size() >= kProvisionalSamples) {  // the median of the first ones
    std::vector<float> samples = track.size_samples;
    std::nth_element(samples.begin(), samples.begin() + samples.size() / 2, samples.end());
    return blob_area_px >
           merge_ratio * ExpectedBlobAreaPx(samples[samples.size() / 2], depth_m, focal_px);
  }
  // Not learnt yet: against every marker's usual size, leniently (the set may mix sizes).
  return usual_size_ > 0 && blob_area_px > options_.merge_area_ratio_any_marker *
                                               ExpectedBlobAreaPx(usual_size_, depth_m, focal_px);
}

void MarkerLabeller::LearnSize(Track& track, double blob_area_px, double depth_m, double focal_px) {
  constexpr size_t kSamplesForMedian = 9;
  constexpr double kLargestLearnt = 1.3;  // blob area / expected: larger ones are not learnt
  const float size = SizeOf(blob_area_px, depth_m, focal_px);
  if (!(size > 0)) return;
  const auto small_enough = [&](float usual) {
    return blob_area_px < kLargestLearnt * ExpectedBlobAreaPx(usual, depth_m, focal_px);
  };
  if (usual_size_ == 0 || small_enough(usual_size_))
    usual_size_ = usual_size_ > 0 ? 0.99f * usual_size_ + 0.01f * size : size;
  if (track.usual_size == 0) {
    track.size_samples.push_back(size);
    if (track.size_samples.size() < kSamplesForMedian) return;
    // The mean of the middle ones: blob areas come in whole pixels (a 1 px disc is a 4, 5 or 6
    // px blob as it moves across the pixels), so one median sample could be any of those.
    std::sort(track.size_samples.begin(), track.size_samples.end());
    constexpr size_t kTrimmed = 2;
    double sum = 0;
    for (size_t i = kTrimmed; i < kSamplesForMedian - kTrimmed; ++i) sum += track.size_samples[i];
    track.usual_size = static_cast<float>(sum / (kSamplesForMedian - 2 * kTrimmed));
    track.size_samples.clear();
    track.size_samples.shrink_to_fit();
  } else if (small_enough(track.usual_size)) {
    track.usual_size = 0.98f * track.usual_size + 0.02f * size;
  }
}

bool MarkerLabeller::IsLive(const Track& track, uint64_t sequence) const {
  const size_t m = static_cast<size_t>(&track - tracks_.data());
  if (m < distrusted_.size() && distrusted_[m]) return false;
  const int64_t ahead = static_cast<int64_t>(sequence) - static_cast<int64_t>(track.sequence);
  return track.live && ahead >= 0 && ahead <= options_.max_coast_groups;
}

bool MarkerLabeller::Unplaced(const Track& track, uint64_t sequence) const {
  if (!track.ever_measured) return true;
  if (IsLive(track, sequence)) return false;
  return static_cast<double>(sequence - track.sequence) > options_.max_extrapolation_groups;
}

Eigen::Vector3d MarkerLabeller::Predict(const Track& track, uint64_t sequence) const {
  const int64_t ahead = static_cast<int64_t>(sequence) - static_cast<int64_t>(track.sequence);
  return track.position_m + static_cast<double>(ahead) * track.velocity_m_per_group;
}

MarkerLabeller::ViewLabels MarkerLabeller::LabelByLiveTracks(View* view, const Camera& camera,
                                                             uint64_t sequence, int marker_count) {
  const std::vector<protocol::Point2D>& points = view->frame.points;
  ViewLabels out{view,
                 &camera,
                 {},
                 std::vector<bool>(points.size(), false),
                 std::vector<bool>(marker_count, false)};
  out.label.assign(points.size(), protocol::kUnlabeled);
  out.large_for.assign(points.size(), -1);
  // Predicted pixel (and depth) of every live track in this camera.
  std::vector<Eigen::Vector2d> predicted(marker_count);
  std::vector<bool> predicts(marker_count, false);
  std::vector<double> depth_m(marker_count, 0);
  for (int m = 0; m < marker_count; ++m) {
    if (!IsLive(tracks_[m], sequence)) continue;
    const Eigen::Vector3d position_m = Predict(tracks_[m], sequence);
    const auto pixel = camera.ProjectToPixel(position_m);
    if (!pixel) continue;
    predicted[m] = *pixel;
    depth_m[m] = camera.PointInCam(position_m).z();
    predicts[m] = true;
  }
  // Candidates within the gate. A merged blob: the nearest point of two predictions, within the
  // blob's radius (+ margin) of both. Nothing farther than `reach_px` matters to either test, so
  // each prediction looks only at the points within it (points sorted by x).
  double reach_px = options_.gate_px;
  for (const protocol::Point2D& point : points) {
    reach_px = std::max(reach_px,
                        std::sqrt(std::max(0.0f, point.area_px) / M_PI) + options_.merge_margin_px);
  }
  std::vector<int> by_x(points.size());
  for (size_t p = 0; p < points.size(); ++p) by_x[p] = static_cast<int>(p);
  std::sort(by_x.begin(), by_x.end(), [&](int a, int b) { return points[a].x < points[b].x; });
  std::vector<Candidate> candidates;
  std::vector<int> nearest_point(marker_count, -1);
  std::vector<double> nearest_px(marker_count, INFINITY);
  for (int m = 0; m < marker_count; ++m) {
    if (!predicts[m]) continue;
    const double x_min = predicted[m].x() - reach_px;
    auto it = std::lower_bound(by_x.begin(), by_x.end(), x_min,
                               [&](int p, double x) { return points[p].x < x; });
    for (; it != by_x.end() && points[*it].x <= predicted[m].x() + reach_px; ++it) {
      const int p = *it;
      if (protocol::IsGivenPosition(points[p])) continue;  // a name, not a blob
      const double d = (predicted[m] - Eigen::Vector2d(points[p].x, points[p].y)).norm();
      if (d > reach_px) continue;
      if (d < nearest_px[m] || (d == nearest_px[m] && p < nearest_point[m]))
        nearest_px[m] = d, nearest_point[m] = p;
      if (d <= options_.gate_px) candidates.push_back({d, m, p});
    }
  }
  std::vector<int> on_blob(points.size(), 0);
  std::vector<int> nearest_on_blob(points.size(), -1);     // the nearest prediction on it
  std::vector<double> second_px(points.size(), INFINITY);  // the next one's distance
  for (int m = 0; m < marker_count; ++m) {
    const int p = nearest_point[m];
    if (p < 0) continue;
    const double merge_radius =
        std::sqrt(std::max(0.0f, points[p].area_px) / M_PI) + options_.merge_margin_px;
    if (nearest_px[m] > merge_radius) continue;
    ++on_blob[p];
    const int n = nearest_on_blob[p];
    if (n < 0 || nearest_px[m] < nearest_px[n]) {
      if (n >= 0) second_px[p] = nearest_px[n];
      nearest_on_blob[p] = m;
    } else {
      second_px[p] = std::min(second_px[p], nearest_px[m]);
    }
  }
  const double focal_px = camera.intrinsics.fx;
  std::vector<bool> merged(points.size(), false);
  for (size_t p = 0; p < points.size(); ++p) {
    merged[p] =
        on_blob[p] >= 2 || (points[p].marker_index == protocol::kMerged && on_blob[p] == 1 &&
                            (!options_.client_merged_needs_lost_marker ||
                             LostMarkerNear(camera, points[p], sequence)));
    const int n = nearest_on_blob[p];
    if (on_blob[p] >= 2 && options_.alone_margin_px > 0 &&
        points[p].marker_index != protocol::kMerged &&
        second_px[p] - nearest_px[n] >= options_.alone_margin_px &&
        !LooksMerged(tracks_[n], points[p].area_px, depth_m[n], focal_px) &&
        !LostMarkerNear(camera, points[p], sequence))
      merged[p] = false;
  }
  RecordMergedBlobs(*view, camera, merged, predicted, predicts, nearest_point, depth_m, &out);
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.distance_px, a.point, a.marker) < std::tie(b.distance_px, b.point, b.marker);
  });
  for (const Candidate& c : candidates) {
    if (out.marker_taken[c.marker] || out.point_taken[c.point]) continue;
    out.point_taken[c.point] = true;    // claimed: by this marker, or by nobody if merged
    out.marker_taken[c.marker] = true;  // a merged blob hides the marker in this camera
    const double area_px = points[c.point].area_px;
    if (merged[c.point]) continue;
    if (LooksMerged(tracks_[c.marker], area_px, depth_m[c.marker], focal_px)) {
      if (points[c.point].marker_index != protocol::kMerged &&
          c.distance_px <= options_.large_blob_max_offset_px &&
          !LostMarkerNear(camera, points[c.point], sequence))
        out.large_for[c.point] = c.marker;
      continue;
    }
    out.label[c.point] = c.marker;
    LearnSize(tracks_[c.marker], area_px, depth_m[c.marker], focal_px);
  }
  return out;
}

double MarkerLabeller::ReacquireRadius(double groups_lost) const {
  return std::min(options_.reacquire_radius_m + options_.reacquire_growth_m_per_group * groups_lost,
                  options_.max_reacquire_radius_m);
}

bool MarkerLabeller::LostMarkerNear(const Camera& camera, const protocol::Point2D& point,
                                    uint64_t sequence) const {
  const Eigen::Vector2d at(point.x, point.y);
  const double blob_radius_px = std::sqrt(std::max(0.0f, point.area_px) / M_PI);
  for (size_t m = 0; m < tracks_.size(); ++m) {
    const Track& track = tracks_[m];
    if (IsLive(track, sequence)) continue;
    const double since = static_cast<double>(sequence - track.sequence);
    if (Unplaced(track, sequence)) {
      if (UnplacedMarkerCouldBeAt(camera, at, m, sequence)) return true;
      continue;
    }
    const auto pixel = camera.ProjectToPixel(track.position_m);
    const double depth_m = camera.PointInCam(track.position_m).z();
    if (!pixel || !(depth_m > 0)) continue;
    const double reach_px = blob_radius_px + options_.merge_margin_px +
                            ReacquireRadius(since) * camera.intrinsics.fx / depth_m;
    if ((*pixel - at).norm() <= reach_px) return true;
  }
  return false;
}

bool MarkerLabeller::OtherUnplacedMarkerCouldBeAt(size_t m, const Eigen::Vector3d& x,
                                                  uint64_t sequence) const {
  for (size_t n = 0; n < tracks_.size(); ++n) {
    if (n == m || !Unplaced(tracks_[n], sequence)) continue;
    const std::vector<Eigen::Vector3d> partners_m = LiveBonePartners(n, sequence);
    if (std::all_of(partners_m.begin(), partners_m.end(), [&](const Eigen::Vector3d& p) {
          return (x - p).norm() <= options_.max_bone_length_m;
        }))
      return true;
  }
  return false;
}

std::vector<Eigen::Vector3d> MarkerLabeller::LiveBonePartners(size_t m, uint64_t sequence,
                                                              std::vector<int>* indices) const {
  std::vector<Eigen::Vector3d> partners_m;
  for (const Bone& bone : bones_) {
    const int self = static_cast<int>(m);
    const int other = bone.from == self ? bone.to : bone.to == self ? bone.from : -1;
    if (other < 0 || other >= static_cast<int>(tracks_.size())) continue;
    if (!IsLive(tracks_[other], sequence)) continue;
    partners_m.push_back(Predict(tracks_[other], sequence));
    if (indices) indices->push_back(other);
  }
  return partners_m;
}

bool MarkerLabeller::UnplacedMarkerCouldBeAt(const Camera& camera, const Eigen::Vector2d& at,
                                             size_t m, uint64_t sequence) const {
  // Within the longest bone of each live bone partner; anywhere without one.
  for (const Eigen::Vector3d& partner_m : LiveBonePartners(m, sequence)) {
    const auto pixel = camera.ProjectToPixel(partner_m);
    const double depth_m = camera.PointInCam(partner_m).z();
    if (!pixel || !(depth_m > 0)) continue;
    if ((*pixel - at).norm() > options_.max_bone_length_m * camera.intrinsics.fx / depth_m)
      return false;
  }
  return true;
}

void MarkerLabeller::RecordMergedBlobs(const View& view, const Camera& camera,
                                       const std::vector<bool>& merged,
                                       const std::vector<Eigen::Vector2d>& predicted,
                                       const std::vector<bool>& predicts,
                                       const std::vector<int>& nearest_point,
                                       const std::vector<double>& depth_m, ViewLabels* out) {
  const auto& points = view.frame.points;
  const double focal_px = camera.intrinsics.fx;
  for (size_t p = 0; p < points.size(); ++p) {
    if (!merged[p]) continue;
    out->point_taken[p] = true;  // nobody's alone
    const double radius_px = std::sqrt(std::max(0.0f, points[p].area_px) / M_PI);
    MergedBlob blob{view.camera_slot, {points[p].x, points[p].y}, {}, {}};
    double expected_area_px = 0, largest_area_px = 0;
    // Its members: the predictions on it (for a blob the client saw merge, whichever point
    // is nearest to them).
    const bool client_merged = points[p].marker_index == protocol::kMerged;
    const Eigen::Vector2d at(points[p].x, points[p].y);
    for (size_t m = 0; m < nearest_point.size(); ++m) {
      if (!predicts[m] || (!client_merged && nearest_point[m] != static_cast<int>(p))) continue;
      if ((predicted[m] - at).norm() > radius_px + options_.merge_margin_px) continue;
      const float size = ExpectedSize(m);
      blob.markers.push_back(static_cast<int>(m));
      blob.size_m2.push_back(tracks_[m].usual_size);
      const double area_px = ExpectedBlobAreaPx(size, depth_m[m], focal_px);
      expected_area_px += area_px;
      largest_area_px = std::max(largest_area_px, area_px);
    }
    // No larger than one of them: the others are hidden (or not there), not merged into it.
    if (blob.markers.size() < 2) continue;
    if (points[p].area_px < options_.merged_min_area_ratio * largest_area_px) continue;
    // Larger than its members together: someone else is in it too.
    if (expected_area_px > 0 && points[p].area_px > options_.merge_area_ratio * expected_area_px)
      continue;
    merged_blobs_.push_back(std::move(blob));
  }
}

std::vector<std::optional<Eigen::Vector3d>> MarkerLabeller::Predictions(uint64_t sequence,
                                                                        int marker_count) const {
  std::vector<std::optional<Eigen::Vector3d>> out(marker_count);
  for (int m = 0; m < marker_count && m < static_cast<int>(tracks_.size()); ++m)
    if (IsLive(tracks_[m], sequence)) out[m] = Predict(tracks_[m], sequence);
  return out;
}

void MarkerLabeller::AddSupport(const std::vector<ViewLabels>& views,
                                const std::vector<std::vector<int>>& candidates,
                                const Eigen::Vector3d& x,
                                std::vector<std::pair<size_t, int>>* points) const {
  const size_t given = points->size();
  for (size_t v = 0; v < views.size(); ++v) {
    const auto in_given = [&](const std::pair<size_t, int>& vp) { return vp.first == v; };
    if (std::any_of(points->begin(), points->begin() + given, in_given)) continue;
    const auto projected = views[v].camera->ProjectToPixel(x);
    if (!projected) continue;
    int nearest = -1;
    double nearest_px = options_.reacquire_inlier_px;
    for (const int p : candidates[v]) {
      const double d = (PixelOf(views[v], p) - *projected).norm();
      if (d <= nearest_px) nearest_px = d, nearest = p;
    }
    if (nearest >= 0) points->push_back({v, nearest});
  }
}

std::vector<size_t> MarkerLabeller::PairViews(const std::vector<std::vector<int>>& candidates) {
  std::vector<size_t> pair_views;
  for (size_t v = 0; v < candidates.size(); ++v)
    if (!candidates[v].empty()) pair_views.push_back(v);
  std::stable_sort(pair_views.begin(), pair_views.end(),
                   [&](size_t x, size_t y) { return candidates[x].size() < candidates[y].size(); });
  if (pair_views.size() > kMaxPairViews) pair_views.resize(kMaxPairViews);
  std::sort(pair_views.begin(), pair_views.end());
  return pair_views;
}

std::vector<int> MarkerLabeller::NearestPoints(std::vector<std::pair<double, int>> by_distance,
                                               size_t keep) {
  std::sort(by_distance.begin(), by_distance.end());
  if (by_distance.size() > keep) by_distance.resize(keep);
  std::vector<int> points;
  for (const auto& [d, p] : by_distance) points.push_back(p);
  return points;
}

Eigen::Vector2d MarkerLabeller::PixelOf(const ViewLabels& view, int point) {
  const auto& p = view.view->frame.points[point];
  return Eigen::Vector2d(p.x, p.y);
}

bool MarkerLabeller::DropMergedLooking(const Track& track, const std::vector<ViewLabels>& views,
                                       const Eigen::Vector3d& x_m,
                                       std::vector<std::pair<size_t, int>>* points,
                                       std::optional<double> single_ratio) const {
  const auto first = points->front();
  const auto second = (*points)[1];
  points->erase(
      std::remove_if(points->begin(), points->end(),
                     [&](const std::pair<size_t, int>& vp) {
                       const ViewLabels& view = views[vp.first];
                       const protocol::Point2D& point = view.view->frame.points[vp.second];
                       // A blob the client saw two of its tracks on must look single.
                       const double ratio = single_ratio.value_or(
                           point.marker_index == protocol::kMerged ? options_.merged_min_area_ratio
                                                                   : options_.merge_area_ratio);
                       return LooksMerged(track, point.area_px, view.camera->PointInCam(x_m).z(),
                                          view.camera->intrinsics.fx, ratio);
                     }),
      points->end());
  // The pair the point was triangulated from must both stand.
  const auto kept = [&](const std::pair<size_t, int>& vp) {
    return std::find(points->begin(), points->end(), vp) != points->end();
  };
  return kept(first) && kept(second);
}

std::optional<double> MarkerLabeller::PairTolerance(size_t m, size_t n) const {
  if (m >= pair_stride_ || n >= pair_stride_) return std::nullopt;
  const PairDistance& pair = pair_distances_[PairIndex(m, n)];
  double tolerance_m = options_.rigid_tolerance_m;
  if (KnownBone(pair)) {
    tolerance_m = options_.bone_tolerance_m;
  } else if (pair.frames < options_.rigid_min_frames ||
             pair.deviation_m > options_.rigid_max_deviation_m) {
    return std::nullopt;  // not known to move together
  }
  return tolerance_m + 2 * pair.deviation_m;
}

std::optional<bool> MarkerLabeller::PairFits(size_t m, size_t n, double distance_m) const {
  const auto tolerance_m = PairTolerance(m, n);
  if (!tolerance_m) return std::nullopt;
  return std::abs(distance_m - pair_distances_[PairIndex(m, n)].mean_m) <= *tolerance_m;
}

int MarkerLabeller::RigidViolations(const Frame3D& frame, size_t m, int* checked) const {
  int violations = 0;
  *checked = 0;
  const Eigen::Vector3d& x = *frame.markers[m].position_m;
  for (size_t n = 0; n < frame.markers.size(); ++n) {
    if (n == m || !frame.markers[n].position_m) continue;
    const double d = (x - *frame.markers[n].position_m).norm();
    const auto fits = PairFits(m, n, d);
    if (!fits) continue;
    ++*checked;
    const PairDistance& pair = pair_distances_[PairIndex(m, n)];
    const bool stepped = options_.max_pair_step_m > 0 && pair.frames > 0 &&
                         pair.last_sequence + 2 >= frame.sequence &&
                         std::abs(d - pair.last_m) > options_.max_pair_step_m;
    violations += !*fits || stepped;
  }
  return violations;
}

int MarkerLabeller::Validate(Frame3D* frame) const {
  // Two views fit 4 coordinates with 3 unknowns: their error says little (and a wrong pair
  // along the epipolar line fits as well as the right one).
  constexpr size_t kFirstNoiseViews = 3;
  int rejected = 0;
  auto reject = [&](size_t m) {
    frame->markers[m].position_m.reset();
    frame->markers[m].camera_slots.clear();
    ++rejected;
  };
  // A live track cannot jump: beyond the jump bound from its prediction it took other blobs.
  for (size_t m = 0; m < frame->markers.size() && m < tracks_.size(); ++m) {
    if (!frame->markers[m].position_m || !IsLive(tracks_[m], frame->sequence)) continue;
    const double since = static_cast<double>(frame->sequence - tracks_[m].sequence);
    const double bound = options_.max_jump_m + options_.reacquire_growth_m_per_group * (since - 1);
    if ((*frame->markers[m].position_m - Predict(tracks_[m], frame->sequence)).norm() > bound)
      reject(m);
  }
  // A first measurement noisier than the group's markers: blobs of others that met by chance.
  if (options_.first_max_noise_ratio > 0) {
    std::optional<double> bound_px;  // worked out for the group's first first measurement
    for (size_t m = 0; m < frame->markers.size(); ++m) {
      const bool first = m >= tracks_.size() || !tracks_[m].ever_measured;
      if (!first || frame->markers[m].camera_slots.size() < kFirstNoiseViews) continue;
      if (!bound_px)
        bound_px = std::max(options_.first_max_noise_ratio * TypicalCentroidNoisePx(*frame, 0),
                            options_.first_min_noise_px);
      if (CentroidNoisePx(frame->markers[m]) > *bound_px) reject(m);
    }
  }
  // Rigid partners: the marker that breaks most of its distances (and more than half) goes
  // first, then the others are checked again without it.
  if (pair_stride_ < frame->markers.size()) return rejected;
  while (true) {
    int worst = -1, worst_violations = 0;
    for (size_t m = 0; m < frame->markers.size(); ++m) {
      if (!frame->markers[m].position_m) continue;
      int checked = 0;
      const int violations = RigidViolations(*frame, m, &checked);
      if (violations > 0 && 2 * violations > checked && violations > worst_violations)
        worst = static_cast<int>(m), worst_violations = violations;
    }
    if (worst < 0) break;
    reject(worst);
  }
  return rejected;
}

void MarkerLabeller::Update(const Frame3D& frame) {
  if (tracks_.size() < frame.markers.size()) tracks_.resize(frame.markers.size());
  UpdateTypicalRms(frame);
  std::vector<size_t> started;
  for (size_t m = 0; m < frame.markers.size(); ++m) {
    const Marker3D& marker = frame.markers[m];
    Track& t = tracks_[m];
    if (!marker.position_m) {
      const int64_t since = static_cast<int64_t>(frame.sequence) - static_cast<int64_t>(t.sequence);
      if (t.live && since > options_.max_coast_groups) t.live = false;
      continue;
    }
    if (!t.live && static_cast<int>(marker.camera_slots.size()) < options_.min_views_to_start)
      continue;
    const int64_t gap = static_cast<int64_t>(frame.sequence) - static_cast<int64_t>(t.sequence);
    const bool distrusted = m < distrusted_.size() && distrusted_[m];
    if (t.live && gap > 0 && gap <= options_.max_coast_groups && !distrusted) {
      const Eigen::Vector3d measured =
          (*marker.position_m - t.position_m) / static_cast<double>(gap);
      const double gain = typical_known_ && typical_rms_px_ > options_.noisy_rms_px
                              ? options_.noisy_velocity_smoothing
                              : options_.velocity_smoothing;
      t.velocity_m_per_group =
          t.velocity_known ? gain * measured + (1 - gain) * t.velocity_m_per_group : measured;
      t.velocity_known = true;
    } else if (t.live && gap > 0 && gap <= options_.max_coast_groups) {
      t.segment = ++segments_started_;  // found again after Validate refused it: velocity kept
    } else {
      started.push_back(m);
      t.segment = ++segments_started_;
    }
    t.position_m = *marker.position_m;
    t.sequence = frame.sequence;
    t.live = true;
    t.ever_measured = true;
  }
  // A track (re)started moves as its nearest neighbour measured before does (the same limb):
  // a head marker at walking speed is 11 mm further on at the next group, a foot 40 mm.
  for (size_t m : started) {
    Track& t = tracks_[m];
    t.velocity_m_per_group.setZero();
    t.velocity_known = false;
    double nearest_m = options_.start_velocity_radius_m;
    for (size_t n = 0; n < frame.markers.size(); ++n) {
      const Track& other = tracks_[n];
      if (n == m || other.sequence != frame.sequence ||
          std::find(started.begin(), started.end(), n) != started.end())
        continue;
      const double d = (other.position_m - t.position_m).norm();
      if (d < nearest_m) {
        nearest_m = d;
        t.velocity_m_per_group = other.velocity_m_per_group;
        t.velocity_known = other.velocity_known;
      }
    }
  }
  UpdatePairDistances(frame);
}

size_t MarkerLabeller::PairIndex(size_t a, size_t b) const { return a * pair_stride_ + b; }

void MarkerLabeller::SetBones(const std::vector<Bone>& bones) {
  bones_ = bones;
  MarkBones();
  FindTwins();
}

void MarkerLabeller::PrimeFrom(const MarkerLabeller& learnt) {
  pair_stride_ = learnt.pair_stride_;
  pair_distances_ = learnt.pair_distances_;
  for (PairDistance& pair : pair_distances_)
    if (pair.frames < options_.rigid_min_frames) pair = PairDistance{};
  MarkBones();
  usual_size_ = learnt.usual_size_;
  tracks_.assign(learnt.tracks_.size(), Track{});
  for (size_t m = 0; m < tracks_.size(); ++m) tracks_[m].usual_size = learnt.tracks_[m].usual_size;
  typical_rms_px_ = learnt.typical_rms_px_;
  typical_known_ = learnt.typical_known_;
}

void MarkerLabeller::StartReversed(const MarkerLabeller& forward, uint64_t mirror_sequence) {
  PrimeFrom(forward);
  for (size_t m = 0; m < tracks_.size(); ++m) {
    const Track& last = forward.tracks_[m];
    if (!last.live || last.sequence > mirror_sequence) continue;
    // One coasting in the last group starts where it was predicted there (its last measurement
    // comes later in the reversed take).
    const double coasted = static_cast<double>(mirror_sequence - last.sequence);
    Track& t = tracks_[m];
    t.live = true;
    t.ever_measured = true;
    t.position_m = last.position_m + coasted * last.velocity_m_per_group;
    t.velocity_m_per_group = -last.velocity_m_per_group;
    t.velocity_known = last.velocity_known;
    t.sequence = 0;
    t.segment = ++segments_started_;
  }
}

void MarkerLabeller::SetMirrors(const std::vector<int>& mirror) {
  mirror_ = mirror;
  FindTwins();
}

void MarkerLabeller::MarkBones() {
  for (const Bone& b : bones_) {
    const size_t from = static_cast<size_t>(b.from), to = static_cast<size_t>(b.to);
    if (from >= pair_stride_ || to >= pair_stride_) continue;
    pair_distances_[PairIndex(from, to)].bone = true;
    pair_distances_[PairIndex(to, from)].bone = true;
  }
}

void MarkerLabeller::UpdateTypicalRms(const Frame3D& frame) {
  constexpr size_t kViews = 3;
  std::vector<double> rms_px;
  for (const Marker3D& marker : frame.markers)
    if (marker.position_m && marker.camera_slots.size() >= kViews)
      rms_px.push_back(marker.rms_reprojection_px);
  if (rms_px.empty()) return;
  std::nth_element(rms_px.begin(), rms_px.begin() + rms_px.size() / 2, rms_px.end());
  const double median_px = rms_px[rms_px.size() / 2];
  typical_rms_px_ = typical_known_ ? 0.95 * typical_rms_px_ + 0.05 * median_px : median_px;
  typical_known_ = true;
}

void MarkerLabeller::UpdatePairDistances(const Frame3D& frame) {
  const size_t count = frame.markers.size();
  if (pair_stride_ < count) {
    pair_stride_ = count;
    pair_distances_.assign(count * count, PairDistance{});  // a bigger set: start again
    MarkBones();
  }
  std::vector<int> measured;
  for (size_t m = 0; m < count; ++m) {
    if (frame.markers[m].position_m && tracks_[m].sequence == frame.sequence)
      measured.push_back(static_cast<int>(m));
  }
  for (size_t i = 0; i < measured.size(); ++i) {
    for (size_t j = i + 1; j < measured.size(); ++j) {
      const size_t a = measured[i], b = measured[j];
      const float d =
          static_cast<float>((*frame.markers[a].position_m - *frame.markers[b].position_m).norm());
      for (PairDistance* p :
           {&pair_distances_[PairIndex(a, b)], &pair_distances_[PairIndex(b, a)]}) {
        ++p->frames;
        // Running mean and mean absolute deviation: a plain average at first, then exponential
        // (a few wrong measurements fade instead of widening it for good).
        const float weight = std::max(1.0f / static_cast<float>(p->frames), 0.02f);
        if (p->frames == 1) p->mean_m = d;
        p->last_m = d;
        p->last_sequence = frame.sequence;
        p->deviation_m += weight * (std::abs(d - p->mean_m) - p->deviation_m);
        p->mean_m += weight * (d - p->mean_m);
      }
    }
  }
}

}  // namespace mocap
