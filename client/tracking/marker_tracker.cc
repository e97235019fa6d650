#include "client/tracking/marker_tracker.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "common/util/check.h"

namespace mocap {

const char* TrackStateName(TrackState state) {
  switch (state) {
    case TrackState::kTracked:
      return "tracked";
    case TrackState::kMerged:
      return "merged";
    case TrackState::kMissing:
      return "missing";
  }
  return "?";
}

MarkerTracker::MarkerTracker(TrackerOptions options, uint8_t threshold)
    : options_(options), threshold_(threshold) {}

void MarkerTracker::Clear() {
  markers_.clear();
  motion_.clear();
  unclaimed_.clear();
  merged_.clear();
}

int MarkerTracker::NumTracked() const {
  return static_cast<int>(std::count_if(markers_.begin(), markers_.end(), [](const auto& m) {
    return m.state == TrackState::kTracked;
  }));
}

void MarkerTracker::BeginFrame(const cv::Mat& grey) {
  MOCAP_CHECK(grey.type() == CV_8UC1 && !grey.empty());
  if (frame_size_ != grey.size()) {
    const bool size_changed = !frame_size_.empty();
    frame_size_ = grey.size();
    if (size_changed) {  // positions in the old frames mean nothing: all lost
      for (auto& m : markers_) m.frames_since_fix = options_.max_coast_frames + 1;
    }
  }
  blobs_.Clear();
  claim_head_.clear();
  claim_count_.clear();
  claimed_.clear();
  detected_.clear();
  unclaimed_.clear();
  fixed_on_.clear();
  merged_.clear();
  detector_ran_ = false;
  const size_t n = markers_.size();
  claim_next_.assign(n, -1);
  done_.assign(n, 0);
  predicted_.resize(n);
  expected_box_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    predicted_[i] = Predict(static_cast<int>(i));
    expected_box_[i] = ExpectedBox(grey, static_cast<int>(i));
    markers_[i].reacquired = false;
  }
}

Eigen::Vector2d MarkerTracker::Predict(int i) const {
  const Motion& m = motion_[i];
  if (!m.has_velocity) return m.last_fix_px;
  return m.last_fix_px + m.velocity_px * (markers_[i].frames_since_fix + 1);
}

// Small markers close together need a small search: 2 px plus twice the marker's radius and
// twice its speed, within [3, search_radius_px_] (the init search uses the full radius). A marker
// never measured (hidden when initialized) is searched for within the init radius only.
int MarkerTracker::SearchRadius(int i) const {
  const Motion& m = motion_[i];
  if (initializing_) return search_radius_px_;
  if (!m.measured) return std::min(search_radius_px_, init_radius_px_);
  const double speed = m.has_velocity ? m.velocity_px.norm() : 0;
  const double radius = 2 + 2 * std::sqrt(m.usual_area_px / M_PI) + 2 * speed;
  return std::clamp(static_cast<int>(std::ceil(radius)), 3, search_radius_px_);
}

// Where marker i's blob and its 1-pixel ring should lie: its usual radius plus 2 px around the
// prediction (clipped to the image; empty when the prediction is off the image). Without a usual
// area: 8 px. A blob that does not fit makes BlobAt label a larger window.
cv::Rect MarkerTracker::ExpectedBox(const cv::Mat& grey, int i) const {
  const Eigen::Vector2d& p = predicted_[i];
  if (!(p.x() >= 0 && p.y() >= 0 && p.x() < grey.cols && p.y() < grey.rows)) return {};
  const double area = motion_[i].usual_area_px;
  const int r = area > 0 ? 2 + static_cast<int>(std::ceil(std::sqrt(area / M_PI))) : 8;
  const int cx = static_cast<int>(p.x()), cy = static_cast<int>(p.y());
  return cv::Rect(cx - r, cy - r, 2 * r + 1, 2 * r + 1) & cv::Rect(0, 0, grey.cols, grey.rows);
}

// Asks the memory system for the image rows of marker i's expected blob, a few markers before it
// is searched: a camera frame is not in cache, and the misses then overlap instead of stalling
// each blob's labelling in turn.
void MarkerTracker::PrefetchAround(const cv::Mat& grey, int i) {
  const cv::Rect& box = expected_box_[i];
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uint8_t* row = grey.ptr<uint8_t>(y);
    __builtin_prefetch(row + box.x);
    __builtin_prefetch(row + box.x + box.width - 1);
  }
}

// A lone claim is believed when the blob is not much larger than the marker usually is and its
// centroid is within max_innovation_px of the prediction (markers with a measured velocity).
bool MarkerTracker::Plausible(int i, const Blob& blob) const {
  const Motion& m = motion_[i];
  if (!m.measured) return true;
  if (m.usual_area_px > 0 && blob.area_px >= options_.merge_area_ratio * m.usual_area_px) {
    return false;
  }
  return !m.has_velocity || (blob.centroid_px - predicted_[i]).norm() <= options_.max_innovation_px;
}

bool MarkerTracker::Searchable(int i) const {
  return motion_[i].has_fix && (markers_[i].frames_since_fix < options_.max_coast_frames ||
                                markers_[i].state == TrackState::kMerged);
}

bool MarkerTracker::TrackableBlob(const Blob& blob) const {
  const DetectorOptions& d = options_.detector;
  if (blob.area_px < d.min_area_px || blob.area_px > d.max_area_px) return false;
  return !(d.reject_border && blob.touches_border);
}

int MarkerTracker::ClaimNearestBlob(const cv::Mat& grey, int i, bool skip_claimed) {
  const auto hit = RingSearch(grey, threshold_, predicted_[i], SearchRadius(i), &blobs_,
                              skip_claimed ? &claimed_ : nullptr);
  if (!hit) return -1;
  int b = blobs_.Find(hit->x(), hit->y());
  if (b < 0) {
    labeller_.BlobAt(grey, threshold_, hit->x(), hit->y(), expected_box_[i]);
    b = labeller_.AddLastBlobTo(&blobs_);
    claim_head_.push_back(-1);
    claim_count_.push_back(0);
    claimed_.push_back(0);
  }
  claim_next_[i] = claim_head_[b];
  claim_head_[b] = i;
  ++claim_count_[b];
  return b;
}

void MarkerTracker::Fix(int i, const Blob& blob) {
  Motion& m = motion_[i];
  TrackedMarker& t = markers_[i];
  const int gap = t.frames_since_fix + 1;
  if (!m.measured && !initializing_)
    t.identity_sure = t.identity_sure && (blob.centroid_px - m.given_px).norm() <= init_radius_px_;
  if (m.measured && t.state == TrackState::kMerged) t.identity_sure = false;
  if (m.has_velocity && !initializing_ &&
      (blob.centroid_px - predicted_[i]).norm() > options_.sure_innovation_px)
    t.identity_sure = false;
  m.has_velocity = (m.measured || m.has_velocity) && gap <= options_.max_coast_frames + 1;
  if (m.has_velocity) m.velocity_px = (blob.centroid_px - m.last_fix_px) / gap;
  m.last_fix_px = blob.centroid_px;
  m.has_fix = true;
  m.measured = true;
  m.usual_area_px =
      m.usual_area_px == 0 ? blob.area_px : 0.8 * m.usual_area_px + 0.2 * blob.area_px;
  t.state = TrackState::kTracked;
  t.position_px = blob.centroid_px;
  t.area_px = blob.area_px;
  t.frames_since_fix = 0;
  done_[i] = 1;
}

void MarkerTracker::NoFix(int i, TrackState state) {
  TrackedMarker& t = markers_[i];
  t.state = state;
  t.position_px = predicted_[i];
  t.area_px = motion_[i].usual_area_px;
  ++t.frames_since_fix;
  done_[i] = 1;
}

void MarkerTracker::ResolveClaims(std::vector<int>* losers) {
  for (int b = 0; b < blobs_.size(); ++b) {
    if (claim_count_[b] == 0) continue;
    const Blob& blob = blobs_[b];
    claimed_[b] = 1;
    if (!TrackableBlob(blob)) {
      for (int i = claim_head_[b]; i >= 0; i = claim_next_[i]) NoFix(i, TrackState::kMissing);
      continue;
    }
    if (claim_count_[b] == 1) {
      const int i = claim_head_[b];
      if (Plausible(i, blob)) {
        FixOnBlob(i, b);
      } else {
        RideMergedBlob(i, blob);  // a neighbour merged in, or not this marker's blob at all
      }
      continue;
    }
    ResolveSharedBlob(b, losers);
  }
}

// Two or more markers found blob b. It is a merge when two of their predictions fall on the blob
// (its bounding box grown by kMergeMarginPx) or it is merge_area_ratio times a marker's usual
// area: all of them are kMerged. Otherwise the marker predicted nearest to the centroid keeps the
// blob; the others are losers and search again.
void MarkerTracker::ResolveSharedBlob(int b, std::vector<int>* losers) {
  constexpr double kMergeMarginPx = 1.5;
  const Blob& blob = blobs_[b];
  auto on_blob = [&](int i) {
    const Eigen::Vector2d& p = predicted_[i];
    return p.x() >= blob.min_x - kMergeMarginPx && p.x() <= blob.max_x + kMergeMarginPx &&
           p.y() >= blob.min_y - kMergeMarginPx && p.y() <= blob.max_y + kMergeMarginPx;
  };
  double usual_area = 0;
  int nearest = -1, num_on_blob = 0;
  double nearest_d2 = 0;
  for (int i = claim_head_[b]; i >= 0; i = claim_next_[i]) {
    usual_area = std::max(usual_area, motion_[i].usual_area_px);
    num_on_blob += on_blob(i) ? 1 : 0;
    const double d2 = (predicted_[i] - blob.centroid_px).squaredNorm();
    if (nearest < 0 || d2 < nearest_d2) std::tie(nearest, nearest_d2) = std::make_tuple(i, d2);
  }
  const bool merged = num_on_blob >= 2 || blob.area_px >= options_.merge_area_ratio * usual_area;
  for (int i = claim_head_[b]; i >= 0; i = claim_next_[i]) {
    if (merged) {
      RideMergedBlob(i, blob);
    } else if (i != nearest) {
      losers->push_back(i);
    }
  }
  if (merged) MarkMerged(b);
  if (!merged) FixOnBlob(nearest, b);
}

// A merged marker is somewhere on its blob: its prediction, kept on the blob's bounding box (so
// that markers merged from the start, with no velocity, move along with the blob), becomes the
// point to search from next frame. Its velocity is kept; nothing here is a measurement.
void MarkerTracker::RideMergedBlob(int i, const Blob& blob) {
  NoFix(i, TrackState::kMerged);
  const Eigen::Vector2d p = predicted_[i];
  const Eigen::Vector2d on_blob(std::clamp(p.x(), blob.min_x - 1.0, blob.max_x + 1.0),
                                std::clamp(p.y(), blob.min_y - 1.0, blob.max_y + 1.0));
  motion_[i].last_fix_px = on_blob;
  // Merged from the start: shown (and sent in the naming frame) where it was given.
  markers_[i].position_px = initializing_ ? motion_[i].given_px : on_blob;
  markers_[i].frames_since_fix = 0;
}

void MarkerTracker::SecondChance(const cv::Mat& grey, const std::vector<int>& losers) {
  for (const int i : losers) {
    const int b = ClaimNearestBlob(grey, i, /*skip_claimed=*/true);
    if (b < 0 || claimed_[b] || !TrackableBlob(blobs_[b])) continue;
    claimed_[b] = 1;
    FixOnBlob(i, b);
    markers_[i].identity_sure = false;
  }
}

void MarkerTracker::FixOnBlob(int i, int b) {
  if (static_cast<int>(fixed_on_.size()) <= b) fixed_on_.resize(blobs_.size(), 0);
  fixed_on_[b] = 1;
  Fix(i, blobs_[b]);
}

void MarkerTracker::MarkMerged(int b) {
  if (static_cast<int>(fixed_on_.size()) <= b) fixed_on_.resize(blobs_.size(), 0);
  fixed_on_[b] = 1;  // not unclaimed: reported as merged
  merged_.push_back(blobs_[b]);
}

void MarkerTracker::CollectUnfixedBlobs() {
  fixed_on_.resize(blobs_.size(), 0);
  for (int b = 0; b < blobs_.size(); ++b)
    if (!fixed_on_[b] && TrackableBlob(blobs_[b])) unclaimed_.push_back(blobs_[b]);
}

void MarkerTracker::DetectAndReacquire(const cv::Mat& grey, double radius_px) {
  detector_ran_ = true;
  DetectBlobsInto(grey, threshold_, options_.detector, &blobs_, &labeller_, &detected_);
  std::vector<std::tuple<double, int, int>> pairs;  // (squared distance, marker, detected blob)
  for (size_t i = 0; i < markers_.size(); ++i) {
    if (markers_[i].state != TrackState::kMissing || Searchable(static_cast<int>(i))) continue;
    if (!motion_[i].measured) continue;  // its given position is stale by now
    for (size_t b = 0; b < detected_.size(); ++b) {
      const double d2 = (detected_[b].centroid_px - motion_[i].last_fix_px).squaredNorm();
      if (d2 <= radius_px * radius_px) pairs.emplace_back(d2, static_cast<int>(i), int(b));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> taken(detected_.size(), 0);
  for (const auto& [d2, i, b] : pairs) {
    if (taken[b] || markers_[i].state != TrackState::kMissing) continue;
    taken[b] = 1;
    Fix(i, detected_[b]);
    motion_[i].has_velocity = false;
    markers_[i].reacquired = true;
    markers_[i].identity_sure = false;
  }
  for (size_t b = 0; b < detected_.size(); ++b) {
    if (!taken[b]) unclaimed_.push_back(detected_[b]);
  }
}

const std::vector<TrackedMarker>& MarkerTracker::Track(const cv::Mat& grey) {
  just_initialized_ = false;
  return TrackWithin(grey, options_.search_radius_px);
}

const std::vector<TrackedMarker>& MarkerTracker::TrackWithin(const cv::Mat& grey,
                                                             double radius_px) {
  search_radius_px_ = static_cast<int>(std::ceil(radius_px));
  BeginFrame(grey);
  const int n = static_cast<int>(markers_.size());
  bool any_lost = false;
  // Prefetch a few markers ahead of the search: the misses overlap, and the lines are still in
  // cache when their marker's turn comes (all markers at once overran the miss buffers).
  constexpr int kPrefetchAhead = 8;
  for (int i = 0; i < std::min(n, kPrefetchAhead); ++i) {
    if (Searchable(i)) PrefetchAround(grey, i);
  }
  for (int i = 0; i < n; ++i) {
    if (i + kPrefetchAhead < n && Searchable(i + kPrefetchAhead)) {
      PrefetchAround(grey, i + kPrefetchAhead);
    }
    if (Searchable(i)) ClaimNearestBlob(grey, i, /*skip_claimed=*/false);
  }
  std::vector<int> losers;
  ResolveClaims(&losers);
  SecondChance(grey, losers);
  CollectUnfixedBlobs();
  for (int i = 0; i < n; ++i) {
    if (!done_[i]) NoFix(i, TrackState::kMissing);
    any_lost = any_lost || (markers_[i].state == TrackState::kMissing && !Searchable(i));
  }
  if (any_lost || options_.detect_every_frame) {
    DetectAndReacquire(grey, options_.reacquire_radius_px);
  }
  return markers_;
}

// The given positions are searched like predictions (ring search, claims, merges), within
// init_radius_px, so that two markers given on one blob start merged rather than one of them
// taking the merged centroid.
const std::vector<TrackedMarker>& MarkerTracker::Initialize(
    const cv::Mat& grey, const std::vector<NamedPosition>& markers,
    std::optional<double> radius_px) {
  Clear();
  for (const auto& named : markers) {
    TrackedMarker t;
    t.name = named.name;
    t.position_px = named.pixel;
    markers_.push_back(t);
    Motion m;
    m.last_fix_px = named.pixel;
    m.given_px = named.pixel;
    m.has_fix = true;  // a position to search from, not a measurement (m.measured)
    motion_.push_back(m);
  }
  initializing_ = true;
  init_radius_px_ = static_cast<int>(std::ceil(radius_px.value_or(options_.init_radius_px)));
  TrackWithin(grey, radius_px.value_or(options_.init_radius_px));
  initializing_ = false;
  just_initialized_ = true;
  for (auto& t : markers_) t.reacquired = false;
  return markers_;
}

const std::vector<TrackedMarker>& MarkerTracker::InitializeFromAllBlobs(const cv::Mat& grey) {
  BlobDetector detector(options_.detector);
  std::vector<NamedPosition> positions;
  for (const Blob& blob : detector.Detect(grey, threshold_)) {
    positions.push_back({"", blob.centroid_px});
  }
  return Initialize(grey, positions);
}

}  // namespace mocap
