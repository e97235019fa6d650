// The client's connection to mocap-server.
//
// Runs its own network thread (Boost.Asio, hidden behind a pimpl so that this header needs no
// Asio). Connects with retry and exponential back-off (100 ms doubling to 2 s); after a server
// restart it reconnects and resumes by itself: Hello, Calibration, the marker set (if this client
// offers one), then frames. Clock alignment with TimeSync runs in the background.
//
// Threading: every public method is thread-safe; SendFrame never blocks. The send queue is
// bounded (`send_queue_capacity` frames): when the network is slower than the camera the oldest
// queued frame is dropped and counted.
//
// Failure: connection problems are states, not exceptions (see Stats::state and last_error).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"
#include "common/protocol/messages.h"

namespace mocap {

struct ServerLinkOptions {
  std::string host = "127.0.0.1";
  uint16_t port = 7878;
  std::string client_name;   // e.g. "cam0"
  uint32_t camera_id = 0;
  std::string access_token;  // empty: none
  Camera calibration;
  std::optional<MarkerSet> offered_marker_set;  // sent after Calibration when set
  size_t send_queue_capacity = 256;              // frames
};

enum class LinkState { kConnecting, kConnected, kRefused, kClosed };
const char* LinkStateName(LinkState state);

struct ServerLinkStats {
  LinkState state = LinkState::kConnecting;
  uint64_t frames_sent = 0;
  uint64_t frames_dropped = 0;  // dropped from a full send queue
  uint64_t reconnects = 0;
  double clock_offset_ms = 0;   // server clock minus client clock, from TimeSync
  double round_trip_ms = 0;
  std::string last_error;       // human-readable, e.g. "connection refused" or the server's Error
};

class ServerLink {
 public:
  explicit ServerLink(ServerLinkOptions options);
  ~ServerLink();  // sends nothing more; closes the connection and joins the network thread
  ServerLink(const ServerLink&) = delete;
  ServerLink& operator=(const ServerLink&) = delete;

  void Start();
  // Queues a frame (drops the oldest when the queue is full). Never blocks.
  void SendFrame(protocol::Frame2D frame);
  // Queues EndOfStream after every queued frame and waits until it is written or `timeout`.
  // Returns true when it was written.
  bool FinishStream(uint64_t frames_sent, std::chrono::milliseconds timeout);

  ServerLinkStats Stats() const;
  // The marker set in use on the server (its own, or the one this client offered), once known.
  std::optional<MarkerSet> ServerMarkerSet() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mocap
