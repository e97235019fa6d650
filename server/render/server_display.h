// The server's main-thread display: the live window (keys, mouse, views) and/or headless PNG
// snapshots every N groups, both reading the latest Frame3D through `DisplaySource` callbacks
// that only copy a shared_ptr or a small value, so rendering never blocks a session.
//
// Snapshots: every `snapshot_every` groups (counted by the server), the latest frame is rendered
// off-screen through each of `snapshot_views` ("free" or a camera name) to
// DIR/<view>_<sequence>.png; Finish() writes DIR/final_<view>.png of the last frame. A camera
// view whose camera has not connected yet is skipped (logged once); at Finish it is an error.
// Units: as scene.h (metres, Z up). Threading: main thread only (GLFW's rule).
// Failure: Create returns an Error when the window cannot be opened (no display: the message
// says to use --headless) or the snapshot folder cannot be created.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/camera/camera_io.h"
#include "common/markers/marker_set.h"
#include "common/util/status.h"
#include "server/frame3d.h"
#include "server/render/live_window.h"
#include "server/render/snapshot.h"
#include "server/render/viewer_state.h"

namespace mocap {

struct DisplaySource {
  std::function<std::shared_ptr<const Frame3D>()> latest_frame;
  std::function<std::optional<MarkerSet>()> marker_set;
  std::function<std::vector<NamedCamera>()> cameras;  // connected so far, any units
  std::function<uint64_t()> groups_processed;
  std::function<std::string()> recording_state;  // e.g. "REC", "not recording"
};

// What keys 1, 2 and 3 do; an empty function logs that the action is not available.
struct DisplayHooks {
  std::function<void(bool on)> set_init_mode;
  std::function<void()> start_recording;
  std::function<void()> stop_and_export;
};

struct DisplayOptions {
  bool window = false;
  int window_width = 1280, window_height = 720;
  int snapshot_every = 0;  // groups; 0: no periodic snapshots
  std::string snapshot_dir;
  std::vector<std::string> snapshot_views = {"free"};
  cv::Size snapshot_size{1280, 720};
  bool show_names_in_snapshots = true;
  std::function<void(const std::string&)> log;  // default: stderr
};

class ServerDisplay {
 public:
  static StatusOr<std::unique_ptr<ServerDisplay>> Create(DisplayOptions options,
                                                         DisplaySource source, DisplayHooks hooks);
  // Call every ~20 ms on the main thread. Returns false once the window asks to quit.
  bool Tick();
  // The final snapshots (when a snapshot folder is set). Call after the server stopped.
  Status Finish();
  int snapshots_written() const { return snapshots_written_; }

 private:
  ServerDisplay(DisplayOptions options, DisplaySource source, DisplayHooks hooks);
  Scene BuildScene();
  void HandleKeys();
  Status Snapshot(const Scene& scene, const std::string& view, const std::string& file);
  void Log(const std::string& line) const;

  DisplayOptions options_;
  DisplaySource source_;
  DisplayHooks hooks_;
  std::unique_ptr<LiveWindow> window_;
  Snapshotter snapshotter_;
  ViewerState viewer_;
  bool orbit_fitted_ = false;
  MarkerHistory history_;
  std::shared_ptr<const Frame3D> last_frame_;
  std::vector<SceneCamera> cameras_;
  uint64_t next_snapshot_group_ = 0;
  int snapshots_written_ = 0;
  std::set<std::string> warned_views_;
  // fps: groups processed in the current one-second window.
  std::chrono::steady_clock::time_point fps_window_start_ = std::chrono::steady_clock::now();
  uint64_t fps_window_groups_ = 0;
  double fps_ = 0;
};

}  // namespace mocap
