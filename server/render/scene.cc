#include "server/render/scene.h"

#include <cstdio>

namespace mocap {

std::string FormatHud(const HudInfo& hud) {
  char head[160];
  std::snprintf(head, sizeof(head), "fps %.1f | markers %d/%d | ", hud.fps, hud.markers_tracked,
                hud.markers_total);
  std::string text = head;
  if (hud.latency_ms >= 0) {
    char latency[64];
    std::snprintf(latency, sizeof(latency), "latency %.2f ms | ", hud.latency_ms);
    text += latency;
  } else {
    text += "latency - | ";
  }
  text += hud.recording.empty() ? "not recording" : hud.recording;
  text += " | view " + (hud.view_name.empty() ? std::string("free") : hud.view_name);
  if (hud.init_mode) text += " | INIT MODE";
  return text + " | H: help";
}

std::vector<std::string> HelpLines() {
  return {"1  marker initialization mode on/off",
          "2  start recording a take",
          "3  stop recording and export",
          "C  cycle views: free, then each calibrated camera",
          "N  marker names on/off",
          "H  this help",
          "mouse: left drag orbit, right drag pan, wheel zoom",
          "Esc  quit"};
}

void MarkerHistory::Update(const Frame3D& frame) {
  if (tracks_.size() < frame.markers.size()) tracks_.resize(frame.markers.size());
  markers_.assign(tracks_.size(), std::nullopt);
  for (size_t i = 0; i < tracks_.size(); ++i) {
    Track& track = tracks_[i];
    const Marker3D* seen = i < frame.markers.size() ? &frame.markers[i] : nullptr;
    if (seen != nullptr && seen->position_m) {
      if (track.last_m && track.missing_frames == 0) {
        track.velocity_m_per_frame = *seen->position_m - *track.last_m;
      } else {
        track.velocity_m_per_frame.setZero();
      }
      track.last_m = seen->position_m;
      track.missing_frames = 0;
      const bool low = seen->rms_reprojection_px > low_quality_px_;
      markers_[i] = SceneMarker{*seen->position_m,
                                low ? MarkerState::kLowQuality : MarkerState::kTracked};
      continue;
    }
    if (!track.last_m) continue;
    if (++track.missing_frames > max_predicted_frames_) {
      track.last_m.reset();
      continue;
    }
    const Eigen::Vector3d predicted =
        *track.last_m + track.velocity_m_per_frame * track.missing_frames;
    markers_[i] = SceneMarker{predicted, MarkerState::kPredicted};
  }
}

Scene SceneFromFrame(const Frame3D& frame, const std::optional<MarkerSet>& marker_set,
                     std::vector<SceneCamera> cameras, double low_quality_px) {
  Scene scene;
  const int count = static_cast<int>(frame.markers.size());
  const bool named = marker_set && marker_set->size() == count;
  for (int i = 0; i < count; ++i) {
    scene.marker_names.push_back(named ? marker_set->names[i] : "M" + std::to_string(i));
    const Marker3D& m = frame.markers[i];
    if (!m.position_m) {
      scene.markers.emplace_back(std::nullopt);
      continue;
    }
    const bool low = m.rms_reprojection_px > low_quality_px;
    scene.markers.emplace_back(
        SceneMarker{*m.position_m, low ? MarkerState::kLowQuality : MarkerState::kTracked});
  }
  if (named) scene.bones = marker_set->bones;
  scene.cameras = std::move(cameras);
  scene.hud.markers_tracked = frame.triangulated();
  scene.hud.markers_total = count;
  scene.hud.sequence = frame.sequence;
  if (frame.available_t_ns > 0 && frame.last_view_t_ns > 0) {
    scene.hud.latency_ms = static_cast<double>(frame.available_t_ns - frame.last_view_t_ns) * 1e-6;
  }
  return scene;
}

}  // namespace mocap
