// The concentric-search marker tracker (after the original system, and beyond it).
//
// Per frame, for each marker: predict its position (constant velocity from its last two
// measurements), search outward from the prediction in concentric rings (RingSearch, bounded by
// `search_radius_px`) for a foreground pixel, label that blob (BlobLabeller::BlobAt, on a window
// the size of the marker's usual blob around its prediction, grown when the blob does not fit)
// and take its intensity-weighted centroid. Only the rows of the blobs' windows and the few ring
// pixels are touched: no full-frame pass and no per-pixel label map while every marker is found.
// A pixel is traced to a blob already found this frame through FrameBlobs (boxes, then runs).
// - Two markers claiming one blob: when both predictions fall on the blob, or its area is
//   >= merge_area_ratio times the larger of their usual areas, it is a merge: both are flagged
//   kMerged and carried on their predictions (kept apart, and kept on the merged blob's box),
//   never given the merged centroid.
//   Otherwise the marker predicted nearest to the blob keeps it and the others search again,
//   skipping claimed blobs.
// - A marker not found (or whose blob touches the border, or exceeds max_area_px) is kMissing:
//   never a stale position. Up to `max_coast_frames` frames after its last measurement it is
//   searched for from its prediction; after that it is re-acquired through the full-frame
//   detector: the nearest new blob within `reacquire_radius_px` of its last measured position.
//   A marker hidden when initialized (never measured) is searched for only around its given
//   position, within the init radius, for max_coast_frames frames: the position a user gave goes
//   stale as the actor moves, and another marker's blob that comes near it is not it.
//
// Units and frames: pixels as in blob.h; `frame` counts Track() calls.
// Threading: bound to one thread. Failure: none on image content; a frame whose size differs
// from the previous one restarts every marker as lost (re-acquired by the detector).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "client/tracking/blob.h"
#include "client/tracking/blob_detector.h"

namespace mocap {

struct TrackerOptions {
  int search_radius_px = 12;        // ring search bound around the prediction
  int max_coast_frames = 10;        // ring searches from the prediction after the last fix
  double reacquire_radius_px = 20;  // detector re-acquisition: distance to the last fix
  double init_radius_px = 30;       // Initialize: distance from the given position
  double merge_area_ratio = 1.5;    // a blob this much larger than usual holds two markers
  double max_innovation_px = 6.0;   // centroid vs constant-velocity prediction, else suspect
  double sure_innovation_px = 3.0;  // ... beyond this, taken but not surely its own
  bool detect_every_frame = false;  // run the detector each frame (for unclaimed blobs)
  DetectorOptions detector;
};

enum class TrackState { kTracked, kMerged, kMissing };
const char* TrackStateName(TrackState state);

struct TrackedMarker {
  std::string name;  // empty for an unnamed (auto-initialized) blob
  TrackState state = TrackState::kMissing;
  // kTracked: the measured centroid. Otherwise the prediction, for display only: not a measurement.
  Eigen::Vector2d position_px{0, 0};
  double area_px = 0;        // of this frame's blob (kTracked), else the usual area
  int frames_since_fix = 0;  // 0 when measured this frame
  bool reacquired = false;   // found by the detector this frame after being lost
  // Tracked from its given position without a break in identity: never re-acquired by the
  // detector (the nearest new blob to where it was lost is a guess, often a neighbour's), and,
  // if hidden when initialized, first found within the init radius of where it was given (not
  // where a merged blob it rode on took it). Nor once it has ridden a merged blob after being
  // measured (which of two markers leaves a merge is a guess), or taken a blob in a second search
  // after another marker nearer that blob won its first (SecondChance: most often a neighbour's
  // blob while its own is hidden), or a blob beyond sure_innovation_px of its prediction. On the
  // CMU walk through the default rig (5 cameras, 640x480), labels said sure but on another
  // marker's blob (the demo's label audit): seed 51 noise-free 5863 of 41558 -> 4 of 17144;
  // seeds 1-71 (8 draws) with 0.2 px noise and 20% dropout 1463 of 42510 -> 416 of 38547, with
  // 10% dropout 1325 of 62828 -> 409 of 60384, for the innovation bound alone. The client sends
  // a name only while sure: a name it does not send is one the server must find by itself
  // (MarkerLabeller), which needs a name per marker once. More rules (a merge before a gap
  // counts too; so does a merge at init) gave 0 wrong of 4556 at seed 51 with 20% dropout, but
  // then auto-labelled runs failed on all 8 draws: 5 with swaps, 3 losing 635-2872 samples.
  bool identity_sure = true;
};

class MarkerTracker {
 public:
  explicit MarkerTracker(TrackerOptions options = {}, uint8_t threshold = 16);

  void SetThreshold(uint8_t threshold) { threshold_ = threshold; }
  uint8_t threshold() const { return threshold_; }
  const TrackerOptions& options() const { return options_; }

  // Replaces every marker and tracks `grey` with the given positions as predictions, searched
  // within init_radius_px: each takes the blob nearest to it; two positions on one blob start
  // kMerged; markers without a blob start missing (re-acquired later). Returns this frame's result.
  struct NamedPosition {
    std::string name;
    Eigen::Vector2d pixel;
  };
  // `radius_px` (default init_radius_px) bounds the search: small for exact positions (the
  // synthetic truth), so that a marker hidden on the first frame starts missing instead of
  // taking a neighbour's blob.
  const std::vector<TrackedMarker>& Initialize(const cv::Mat& grey,
                                               const std::vector<NamedPosition>& markers,
                                               std::optional<double> radius_px = std::nullopt);
  // Replaces every marker with one unnamed marker per detected blob.
  const std::vector<TrackedMarker>& InitializeFromAllBlobs(const cv::Mat& grey);
  void Clear();

  // Tracks one frame; the result has one entry per marker, in Initialize order.
  const std::vector<TrackedMarker>& Track(const cv::Mat& grey);
  const std::vector<TrackedMarker>& markers() const { return markers_; }
  // Blobs of the last frame no marker was fixed on and not merged: those the markers' searches
  // found but did not take (implausible; every frame), and those no search reached (only in frames
  // where the detector ran: detect_every_frame, Initialize, or re-acquisition of a lost marker).
  const std::vector<Blob>& unclaimed_blobs() const { return unclaimed_; }
  // Blobs of the last frame that two or more markers merged on (each once).
  const std::vector<Blob>& merged_blobs() const { return merged_; }
  bool detector_ran() const { return detector_ran_; }
  // The markers are those of the Initialize frame (no Track since): merged ones at their given
  // positions.
  bool just_initialized() const { return just_initialized_; }
  int NumTracked() const;

 private:
  struct Motion {
    Eigen::Vector2d last_fix_px{0, 0};  // or the init position before the first fix
    Eigen::Vector2d given_px{0, 0};     // the init position
    Eigen::Vector2d velocity_px{0, 0};  // per frame
    double usual_area_px = 0;           // running mean of measured areas
    bool has_fix = false;               // last_fix_px is where to search from
    bool measured = false;              // ... and a measured centroid (not an init position)
    bool has_velocity = false;
  };
  const std::vector<TrackedMarker>& TrackWithin(const cv::Mat& grey, double radius_px);
  void BeginFrame(const cv::Mat& grey);
  Eigen::Vector2d Predict(int i) const;
  bool Searchable(int i) const;
  bool Plausible(int i, const Blob& blob) const;
  cv::Rect ExpectedBox(const cv::Mat& grey, int i) const;
  void PrefetchAround(const cv::Mat& grey, int i);
  int SearchRadius(int i) const;
  bool TrackableBlob(const Blob& blob) const;
  // Ring search + flood fill for marker i; records the claim. Returns the blob index or -1.
  int ClaimNearestBlob(const cv::Mat& grey, int i, bool skip_claimed);
  void ResolveClaims(std::vector<int>* losers);
  void ResolveSharedBlob(int b, std::vector<int>* losers);
  void RideMergedBlob(int i, const Blob& blob);
  void SecondChance(const cv::Mat& grey, const std::vector<int>& losers);
  void FixOnBlob(int i, int b);  // Fix on ring-searched blob b
  void MarkMerged(int b);        // ring-searched blob b is a merge -> merged_
  void CollectUnfixedBlobs();    // the ring-searched blobs nobody was fixed on -> unclaimed_
  // Runs the detector; gives lost markers the nearest new blob; the rest become unclaimed.
  void DetectAndReacquire(const cv::Mat& grey, double radius_px);
  void Fix(int i, const Blob& blob);
  void NoFix(int i, TrackState state);

  TrackerOptions options_;
  uint8_t threshold_;
  std::vector<TrackedMarker> markers_;
  std::vector<Motion> motion_;
  BlobLabeller labeller_;
  FrameBlobs blobs_;                        // this frame's ring-searched blobs
  cv::Size frame_size_;                     // of the previous frame
  std::vector<int> claim_head_;             // per blob: first claiming marker, -1 if none
  std::vector<int> claim_count_;            // per blob: how many markers found it
  std::vector<char> claimed_;               // per blob: owned by a marker (or merged, or rejected)
  std::vector<char> fixed_on_;              // per blob: a marker was fixed on it
  std::vector<int> claim_next_;             // per marker: next marker claiming the same blob
  std::vector<Eigen::Vector2d> predicted_;  // per marker, this frame
  std::vector<cv::Rect> expected_box_;      // per marker, this frame (ExpectedBox)
  std::vector<char> done_;                  // per marker: resolved this frame
  std::vector<Blob> detected_;              // this frame's detector output
  std::vector<Blob> unclaimed_;
  std::vector<Blob> merged_;
  bool just_initialized_ = false;
  bool detector_ran_ = false;
  int search_radius_px_ = 0;  // this frame's ring-search bound
  bool initializing_ = false;
  int init_radius_px_ = 0;  // of the last Initialize
};

}  // namespace mocap
