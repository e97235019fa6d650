// The mocap-client process: calibration, frame source, tracker and server link, run headless or
// behind the --gui initialization window.
//
// Flow: read the calibration, open the source, read the first frame, pick the threshold
// (--threshold or AutoThreshold of the first frame), initialize the markers (--init FILE,
// --auto-init, or a synthetic source's true first-frame markers), offer the marker names to the
// server as a MarkerSet, wait up to `marker_set_wait_s` for the server's set, then track and send
// one Frame2D per frame until the end of the source (FinishStream) or SIGINT/SIGTERM.
//
// Threading: runs on the calling thread (the ServerLink has its own network thread).
// Failure: RunClient returns the exit code: 0 done, 1 a failure (message on stderr naming the
// file, source or server), 2 a usage error.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/app/streamer.h"
#include "client/net/server_link.h"
#include "client/source/frame_source.h"
#include "client/tracking/marker_tracker.h"
#include "common/camera/camera.h"

namespace mocap {

struct ClientOptions {
  std::string server_host = "127.0.0.1";
  uint16_t server_port = 7878;
  uint32_t camera_id = 0;
  std::string calib_path;
  std::string source_uri;
  std::string name;       // empty: the calibration file's stem
  std::string init_path;  // --init
  bool auto_init = false;
  bool gui = false;
  // Also send the blobs no marker claims (unlabelled), so that the server can label them by its
  // 3D tracks and re-acquire lost markers; off (--tracked-only): only the tracked markers.
  bool send_unlabeled = true;
  double fps = 0;      // pacing of file and synthetic sources; 0: as fast as possible
  int threshold = -1;  // -1: automatic
  std::string token;
  double marker_set_wait_s = 10;
};

// What a running client holds; shared by the headless loop and the GUI.
struct ClientContext {
  ClientOptions options;
  std::string name;
  Camera camera;
  std::unique_ptr<FrameSource> source;
  MarkerTracker tracker;
};

// Sends tracked frames to the server: owns the ServerLink (created on Start), keeps the
// name-to-index map up to date with the server's marker set, and prints the status line.
class Streaming {
 public:
  explicit Streaming(ClientContext* context);
  // Connects (once) offering `offered`; with `wait`, blocks up to marker_set_wait_s for the
  // server's marker set (printing why it waits).
  void Start(const std::optional<MarkerSet>& offered, bool wait);
  bool started() const { return link_ != nullptr; }
  // The tracker's current result as one Frame2D, through the source's fault injection (a test
  // path: synth:...&wrong=P), queued for sending.
  void Send(const Frame& frame);
  // The markers were re-initialized (names changed): rebuild the index map.
  void MarkersChanged() { map_valid_ = false; }
  // Counts a processed frame and prints the status line once a second.
  void Tick(std::chrono::steady_clock::time_point now);
  // EndOfStream after every queued frame; false (with a message) when it could not be delivered.
  // Logs the frames sent and what the fault injection did (when on).
  bool Finish();
  uint64_t frames_queued() const { return frames_queued_; }

 private:
  void RefreshMap();

  ClientContext* context_;
  std::unique_ptr<ServerLink> link_;
  std::optional<MarkerSet> server_set_;
  std::vector<int32_t> server_index_;
  bool map_valid_ = false;
  uint64_t frames_queued_ = 0;
  FrameStats stats_;
};

// The marker set this client offers: a synthetic source's full take (names in take order),
// else the tracker's named markers; nullopt when it has no names (auto-init).
std::optional<MarkerSet> OfferedMarkerSet(const ClientContext& context);

int RunClient(const ClientOptions& options);

// Set by SIGINT/SIGTERM once RunClient is running.
bool StopRequested();
// Reads the next frame, retrying a failed device once a second (with a message each time).
// False at the end of the source or when stopped.
bool ReadNextFrame(ClientContext* context, Frame* frame);

}  // namespace mocap
