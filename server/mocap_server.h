// The mocap server as a class that can be started and stopped in-process (tests bind port 0).
//
// Threads: `network_threads` run the Boost.Asio io_context (acceptor and sessions, each session
// on its own strand); one pipeline worker synchronizes, triangulates and records (pipeline.h);
// the caller's thread is left free (the main thread renders in a later issue, reading
// LatestFrame()). Stop() closes the acceptor and every session, joins the network threads, then
// drains the pipeline (open groups are released, so nothing received is lost).
//
// Cameras are known by their Hello name: a camera that reconnects under the same name gets its
// old slot back. The first MarkerSet (from `options.marker_set` or the first client) wins.
// Failure: Start() returns an Error naming the address when it cannot listen. A client never
// brings the server down: its session is closed with a logged reason.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "common/camera/camera_io.h"
#include "common/formats/marker_take.h"
#include "common/markers/marker_set.h"
#include "common/util/status.h"
#include "server/export/filters.h"
#include "server/frame3d.h"
#include "server/frame_synchronizer.h"
#include "server/server_stats.h"
#include "server/take_recorder.h"

namespace mocap {

struct ServerOptions {
  std::string bind_address = "0.0.0.0";
  uint16_t port = 7878;      // 0: an ephemeral port (see port())
  std::string access_token;  // empty: none needed
  std::optional<MarkerSet> marker_set;
  SyncOptions sync;
  // One thread serves 16 cameras at 240 Hz with room to spare; on the 2-core reference machine
  // it halves the load benchmark's p99 latency against 2 threads (fewer threads to wake and
  // contend). More help only when parsing, not waking, is the cost.
  int network_threads = 1;
  int max_clients = 64;
  size_t pipeline_queue_capacity = 8192;              // frames
  size_t session_write_queue_capacity = 256;          // messages per session
  std::chrono::milliseconds handshake_timeout{5000};  // Hello + Calibration
  std::chrono::milliseconds drop_grace{3000};         // a dropped camera counts as done after this
  TakeRecorder* recorder = nullptr;  // not owned: journals takes (take_recorder.h); null: none
  bool quiet = false;                // no session log lines on stderr
  std::optional<MarkerOneEuroOptions>
      live_filter;  // --filter: LatestFrame and the callback filtered
};

class MocapServer {
 public:
  explicit MocapServer(ServerOptions options);
  ~MocapServer();  // Stop()
  MocapServer(const MocapServer&) = delete;
  MocapServer& operator=(const MocapServer&) = delete;

  Status Start();
  uint16_t port() const;  // the bound port, after Start()
  void Stop();

  std::shared_ptr<const Frame3D> LatestFrame() const;
  // Called on the pipeline thread for every group. Set before Start().
  void SetFrameCallback(std::function<void(const Frame3D&)> callback);
  ServerStats& stats();
  std::optional<MarkerSet> marker_set() const;
  // --exit-when-done: at least one camera connected, and every camera sent EndOfStream or has
  // been gone for longer than `drop_grace` without reconnecting.
  bool AllCamerasDone() const;
  double FrameRateHz() const;
  // Every camera that connected so far (by slot order), calibration in metres; for the renderer.
  std::vector<NamedCamera> Cameras() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mocap
