// What the renderer draws: markers with a state, bones, calibrated cameras and a heads-up line.
// A Scene is built on the main thread from the latest Frame3D (MarkerHistory keeps what a single
// frame does not know: where a marker that is missing now was heading).
//
// Units and frames: world frame of the calibrations, metres, Z up; cameras in metres.
// Threading: plain values; MarkerHistory is bound to one thread.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"
#include "server/frame3d.h"

namespace mocap {

struct SceneCamera {
  std::string name;
  Camera camera_m;  // translation in metres
};

enum class MarkerState {
  kTracked,     // triangulated in this frame with a good reprojection error
  kLowQuality,  // triangulated, but its reprojection RMS is above the threshold
  kPredicted,   // missing now (a gap): drawn where it would be at its last velocity
};

struct SceneMarker {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  MarkerState state = MarkerState::kTracked;
};

struct HudInfo {
  double fps = 0;            // frame groups per second (live: processed by the server)
  int markers_tracked = 0;   // triangulated in the frame shown
  int markers_total = 0;     // markers in the set
  double latency_ms = -1;    // capture of the last view to 3D result; < 0: unknown
  std::string recording;     // e.g. "REC take 2", "not recording"
  std::string view_name;     // "free" or the camera's name
  bool init_mode = false;    // marker initialization mode (key 1)
  uint64_t sequence = 0;     // of the frame shown
};

struct Scene {
  std::vector<std::string> marker_names;
  std::vector<std::optional<SceneMarker>> markers;  // indexed like marker_names; nullopt: not drawn
  std::vector<Bone> bones;
  std::vector<SceneCamera> cameras;
  HudInfo hud;
  bool show_names = false;
  bool show_help = false;
};

// "fps 120.0 | markers 38/41 | latency 0.42 ms | REC take 2 | view cam0 | H: help".
std::string FormatHud(const HudInfo& hud);
// The lines of the help overlay (key bindings).
std::vector<std::string> HelpLines();

// Turns successive frames into scene markers: tracked, low quality (rms above
// `low_quality_px`) or predicted (missing for at most `max_predicted_frames` frames, moved on at
// the velocity it had between its last two sightings).
class MarkerHistory {
 public:
  explicit MarkerHistory(double low_quality_px = 2.0, int max_predicted_frames = 60)
      : low_quality_px_(low_quality_px), max_predicted_frames_(max_predicted_frames) {}
  // Call once per distinct frame (the same frame twice counts as a frame without news).
  void Update(const Frame3D& frame);
  const std::vector<std::optional<SceneMarker>>& markers() const { return markers_; }

 private:
  struct Track {
    std::optional<Eigen::Vector3d> last_m;
    Eigen::Vector3d velocity_m_per_frame = Eigen::Vector3d::Zero();
    int missing_frames = 0;
  };
  double low_quality_px_;
  int max_predicted_frames_;
  std::vector<Track> tracks_;
  std::vector<std::optional<SceneMarker>> markers_;
};

// A scene of one frame (no history: missing markers are not drawn), for snapshots of a take.
// Names come from `marker_set` when it has as many markers as the frame, else M0, M1, ...
Scene SceneFromFrame(const Frame3D& frame, const std::optional<MarkerSet>& marker_set,
                     std::vector<SceneCamera> cameras, double low_quality_px = 2.0);

}  // namespace mocap
