#include "client/app/streamer.h"

#include <cstdio>

namespace mocap {

std::vector<int32_t> MapNamesToServerIndices(const std::vector<TrackedMarker>& markers,
                                             const MarkerSet* server_set) {
  std::vector<int32_t> indices(markers.size(), protocol::kUnlabeled);
  if (server_set == nullptr) return indices;
  for (size_t i = 0; i < markers.size(); ++i) {
    if (!markers[i].name.empty()) indices[i] = server_set->IndexOf(markers[i].name);
    if (indices[i] < 0) indices[i] = protocol::kUnlabeled;
  }
  return indices;
}

protocol::Frame2D MakeFrame2D(uint32_t camera_id, const Frame& frame,
                              const std::vector<TrackedMarker>& markers,
                              const std::vector<int32_t>& server_index,
                              const std::vector<Blob>* unclaimed, const std::vector<Blob>* merged,
                              bool naming_frame) {
  protocol::Frame2D out;
  out.camera_id = camera_id;
  out.sequence = frame.sequence;
  out.capture_t_ns = frame.capture_t_ns;
  for (size_t i = 0; i < markers.size(); ++i) {
    // A label only where the tracker is sure of it (the server names blobs from its 3D tracks).
    const bool sure = markers[i].identity_sure && i < server_index.size();
    const int32_t index = sure ? server_index[i] : protocol::kUnlabeled;
    if (naming_frame && markers[i].state == TrackState::kMerged && index >= 0) {
      out.points.push_back({index, markers[i].position_px.x(), markers[i].position_px.y(), 0.0f});
      continue;
    }
    if (markers[i].state != TrackState::kTracked) continue;
    out.points.push_back({index, markers[i].position_px.x(), markers[i].position_px.y(),
                          static_cast<float>(markers[i].area_px)});
  }
  for (const auto& [blobs, index] : {std::make_pair(unclaimed, protocol::kUnlabeled),
                                     std::make_pair(merged, protocol::kMerged)}) {
    if (blobs == nullptr) continue;
    for (const Blob& blob : *blobs) {
      out.points.push_back(
          {index, blob.centroid_px.x(), blob.centroid_px.y(), static_cast<float>(blob.area_px)});
    }
  }
  return out;
}

std::string StatusLine(const std::string& name, double fps,
                       const std::vector<TrackedMarker>& markers, const ServerLinkStats& link) {
  int tracked = 0, merged = 0, lost = 0;
  for (const auto& m : markers) {
    tracked += m.state == TrackState::kTracked;
    merged += m.state == TrackState::kMerged;
    lost += m.state == TrackState::kMissing;
  }
  char text[256];
  std::snprintf(text, sizeof(text),
                "%s: %.1f fps | markers %d tracked, %d merged, %d lost | frames %llu sent, %llu "
                "dropped | server %s",
                name.c_str(), fps, tracked, merged, lost,
                static_cast<unsigned long long>(link.frames_sent),
                static_cast<unsigned long long>(link.frames_dropped), LinkStateName(link.state));
  std::string line = text;
  if (link.state != LinkState::kConnected && !link.last_error.empty()) {
    line += " (" + link.last_error + ")";
  }
  return line;
}

std::string FrameStats::MaybeStatusLine(const std::string& name, Clock::time_point now,
                                        const std::vector<TrackedMarker>& markers,
                                        const ServerLinkStats& link) {
  const double seconds = std::chrono::duration<double>(now - interval_start_).count();
  if (seconds < 1.0) return "";
  const double fps = frames_in_interval_ / seconds;
  interval_start_ = now;
  frames_in_interval_ = 0;
  return StatusLine(name, fps, markers, link);
}

}  // namespace mocap
