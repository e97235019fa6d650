// One client's TCP session on the server (Boost.Asio), on its own strand.
//
// Order: Hello (version, token), Calibration, then MarkerSet (optional), Frame2D..., EndOfStream;
// TimeSyncRequest at any time after Hello. Anything else, bad bytes, a wrong version or token, or
// no Calibration within the handshake timeout closes this session only: an Error reply is sent
// where possible and a log line names the client (its name, or its address before Hello) and
// the reason. Messages decoded before a bad one are kept.
//
// Threading: every handler runs on the session's strand; Send() and Close() may be called from
// any thread (they post to the strand). One async write in flight; the write queue is bounded
// (a client that does not read its replies is closed).
#pragma once

#include <boost/asio.hpp>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"
#include "common/protocol/messages.h"
#include "common/util/status.h"

namespace mocap {

class Session;

// What a session needs from the server. Thread-safe; called from the sessions' strands.
class SessionHost {
 public:
  virtual ~SessionHost() = default;
  virtual const std::string& access_token() const = 0;
  // A slot for the camera called `name`, or an Error (that name is already connected).
  virtual StatusOr<int> RegisterCamera(const std::string& name, const Camera& camera_m,
                                       const std::shared_ptr<Session>& session) = 0;
  virtual void UnregisterCamera(int slot, bool ended) = 0;
  // First wins: nullopt when `set` became the marker set, else the name of whoever set it.
  virtual std::optional<std::string> OfferMarkerSet(const MarkerSet& set,
                                                    const std::string& camera) = 0;
  virtual std::optional<MarkerSet> CurrentMarkerSet() const = 0;
  virtual void OnFrame(int slot, protocol::Frame2D frame, int64_t clock_offset_ns) = 0;
  virtual void OnEndOfStream(int slot) = 0;
  // A Control message (start/stop recording) from `client`; returns the text of the Status reply.
  virtual std::string OnControl(protocol::ControlCommand command, const std::string& client) {
    (void)command, (void)client;
    return "this server does not record";
  }
  virtual void OnSessionClosed(const Session* session) = 0;
  virtual void Log(const std::string& line) = 0;
};

struct SessionOptions {
  std::chrono::milliseconds handshake_timeout{5000};  // Hello and Calibration must arrive by then
  // After the handshake, a complete message at least this often (a client sends a TimeSync
  // every second even when its camera gives nothing): else the session is closed.
  std::chrono::milliseconds idle_timeout{5000};
  size_t write_queue_capacity = 256;                  // messages
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(boost::asio::ip::tcp::socket socket, SessionHost* host, SessionOptions options);
  void Start();
  // Queues a message to the client (thread-safe).
  void Send(protocol::Message message);
  // Sends `error` (if given), then closes (thread-safe).
  void Close(std::optional<protocol::ErrorMessage> error = std::nullopt);
  // Closes now, dropping unsent replies (server shutdown; thread-safe).
  void Abort();
  // The client's name once it said Hello, else its address.
  std::string Describe() const;

 private:
  enum class State { kAwaitHello, kAwaitCalibration, kStreaming, kEnded, kClosing };
  void DoRead();
  void OnBytes(size_t n);
  bool Handle(protocol::Message& message);  // false: the session is closing
  bool OnHello(const protocol::Hello& hello);
  bool OnCalibration(const protocol::Calibration& calibration);
  void OnMarkerSet(const protocol::MarkerSetMessage& message);
  bool OnControl(const protocol::Control& control);
  void OnTimeSync(const protocol::TimeSyncRequest& request, int64_t receive_t_ns);
  bool Fail(protocol::ErrorCode code, const std::string& reason);
  void QueueWrite(const protocol::Message& message);
  void DoWrite();
  void Shutdown();
  void CheckIdle();  // re-arms itself every second while streaming

  boost::asio::ip::tcp::socket socket_;
  boost::asio::steady_timer handshake_timer_;
  SessionHost* host_;
  const SessionOptions options_;
  std::string address_;
  std::string name_;
  State state_ = State::kAwaitHello;
  int slot_ = -1;
  int64_t clock_offset_ns_ = 0;
  int64_t last_message_t_ns_ = 0;  // steady clock, network thread
  std::optional<int64_t> fallback_offset_ns_;  // min(t1 - t0) while the client sends no estimate
  std::vector<uint8_t> read_buffer_;
  std::vector<uint8_t> rx_;
  std::deque<std::shared_ptr<std::vector<uint8_t>>> writes_;
  bool close_after_writes_ = false;
  bool closed_ = false;
};

}  // namespace mocap
