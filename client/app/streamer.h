// From tracker results to the wire: maps the client's marker names to the server's marker-set
// indices, builds one protocol::Frame2D per camera frame, and formats the once-a-second status
// line.
//
// Units: pixels (distorted, as measured), nanoseconds on the client's steady clock.
// Threading: pure functions; FrameStats is bound to one thread.
// Failure: none; a name missing from the server's set is sent unlabelled (kUnlabeled).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "client/net/server_link.h"
#include "client/source/frame_source.h"
#include "client/tracking/marker_tracker.h"
#include "common/markers/marker_set.h"
#include "common/protocol/messages.h"

namespace mocap {

// For each marker: its index in `server_set`, or protocol::kUnlabeled (unnamed or not in the set).
std::vector<int32_t> MapNamesToServerIndices(const std::vector<TrackedMarker>& markers,
                                             const MarkerSet* server_set);

// Every kTracked marker (labelled through `server_index` while its identity is sure, else
// unlabelled), then, when given, the blobs no marker
// was fixed on (unlabelled) and the blobs markers merged on (kMerged). Merged and missing
// markers themselves are not sent, but in the `naming_frame` (the frame the markers were named
// in): there, a named marker that shares its blob with another (kMerged, still sure) is sent
// labelled at the position it was given, with area 0. The user's click (or the synthetic
// truth) is the only word this camera has on which of them is where; the server names the
// markers from these labels, and a marker hidden in a blob at the start would otherwise take
// its name from the first blob the tracker finds it on later, often a neighbour's (the CMU walk
// at seed 51: RWRA on RFIN's).
protocol::Frame2D MakeFrame2D(uint32_t camera_id, const Frame& frame,
                              const std::vector<TrackedMarker>& markers,
                              const std::vector<int32_t>& server_index,
                              const std::vector<Blob>* unclaimed,
                              const std::vector<Blob>* merged = nullptr, bool naming_frame = false);

// Counts over the last status interval.
class FrameStats {
 public:
  using Clock = std::chrono::steady_clock;
  explicit FrameStats(Clock::time_point start) : interval_start_(start) {}
  void CountFrame() { ++frames_in_interval_; }
  // The status line when at least a second has passed since the last one, else empty.
  std::string MaybeStatusLine(const std::string& name, Clock::time_point now,
                              const std::vector<TrackedMarker>& markers,
                              const ServerLinkStats& link);

 private:
  Clock::time_point interval_start_;
  uint64_t frames_in_interval_ = 0;
};

// "cam0: 120.0 fps | markers 40 tracked, 1 merged, 0 lost | frames 1200 sent, 0 dropped |
// server connected" (with the link's last error when not connected).
std::string StatusLine(const std::string& name, double fps,
                       const std::vector<TrackedMarker>& markers, const ServerLinkStats& link);

}  // namespace mocap
