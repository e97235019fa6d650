#include "client/net/server_link.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/asio.hpp>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "common/protocol/codec.h"

namespace mocap {

namespace asio = boost::asio;
using asio::ip::tcp;
using protocol::DecodeStatus;

const char* LinkStateName(LinkState state) {
  switch (state) {
    case LinkState::kConnecting: return "connecting";
    case LinkState::kConnected: return "connected";
    case LinkState::kRefused: return "refused";
    case LinkState::kClosed: return "closed";
  }
  return "unknown";
}

namespace {
int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
constexpr auto kMinBackoff = std::chrono::milliseconds(100);
constexpr auto kMaxBackoff = std::chrono::milliseconds(2000);
constexpr size_t kFramesPerWrite = 16;  // frames gathered into one write when queued up
constexpr int kSyncSamples = 8;         // TimeSync replies kept; the fastest round trip wins
}  // namespace

// Everything with a socket runs on the one network thread; the mutex guards what the caller's
// threads share with it (frame queue, stats, marker set, end-of-stream request).
class ServerLink::Impl {
 public:
  explicit Impl(ServerLinkOptions options)
      : options_(std::move(options)), socket_(io_), retry_timer_(io_), sync_timer_(io_) {}

  void Start() {
    asio::post(io_, [this] { Connect(); });
    thread_ = std::thread([this] { io_.run(); });
  }

  void Stop() {
    asio::post(io_, [this] {
      stopping_ = true;
      CloseSocket();
      retry_timer_.cancel();
      sync_timer_.cancel();
    });
    if (thread_.joinable()) thread_.join();
    std::lock_guard<std::mutex> lock(mu_);
    stats_.state = LinkState::kClosed;
  }

  void SendFrame(protocol::Frame2D frame) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (frames_.size() >= std::max<size_t>(1, options_.send_queue_capacity)) {
        frames_.pop_front();
        ++stats_.frames_dropped;
      }
      frames_.push_back(std::move(frame));
    }
    Kick();
  }

  bool FinishStream(uint64_t frames_sent, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mu_);
    finish_requested_ = true;
    eos_frames_ = frames_sent;
    lock.unlock();
    Kick();
    lock.lock();
    return finished_cv_.wait_for(lock, timeout, [this] { return eos_written_; });
  }

  ServerLinkStats Stats() const {
    std::lock_guard<std::mutex> lock(mu_);
    return stats_;
  }
  std::optional<MarkerSet> ServerMarkerSet() const {
    std::lock_guard<std::mutex> lock(mu_);
    return server_marker_set_;
  }

 private:
  void Kick() {
    if (!kick_pending_.exchange(true)) {
      asio::post(io_, [this] {
        kick_pending_ = false;
        MaybeWrite();
      });
    }
  }

  void SetState(LinkState state, const std::string& error = {}) {
    std::lock_guard<std::mutex> lock(mu_);
    stats_.state = state;
    if (!error.empty()) stats_.last_error = error;
  }

  void Connect() {
    if (stopping_) return;
    SetState(LinkState::kConnecting);
    auto endpoints = resolver_.resolve(options_.host, std::to_string(options_.port), resolve_error_);
    if (resolve_error_) return Retry("cannot resolve " + options_.host + ": " + resolve_error_.message());
    asio::async_connect(socket_, endpoints, [this](boost::system::error_code ec, const tcp::endpoint&) {
      if (stopping_) return;
      if (ec) return Retry("cannot connect to " + options_.host + ":" +
                           std::to_string(options_.port) + ": " + ec.message());
      OnConnected();
    });
  }

  void Retry(const std::string& reason) {
    CloseSocket();
    if (stopping_ || refused_) return;
    SetState(LinkState::kConnecting, reason);
    retry_timer_.expires_after(backoff_);
    backoff_ = std::min<std::chrono::milliseconds>(backoff_ * 2, kMaxBackoff);
    retry_timer_.async_wait([this](boost::system::error_code ec) {
      if (!ec) Connect();
    });
  }

  void OnConnected() {
    boost::system::error_code ignored;
    socket_.set_option(tcp::no_delay(true), ignored);
    backoff_ = kMinBackoff;
    connected_ = true;
    ++generation_;
    rx_.clear();
    control_.clear();
    {
      std::lock_guard<std::mutex> lock(mu_);
      stats_.state = LinkState::kConnected;
      if (ever_connected_) ++stats_.reconnects;
      ever_connected_ = true;
    }
    QueueControl(protocol::Hello{options_.client_name, options_.camera_id,
                                 protocol::kProtocolVersion, options_.access_token});
    QueueControl(protocol::Calibration{options_.calibration});
    if (options_.offered_marker_set) {
      QueueControl(protocol::MarkerSetMessage{*options_.offered_marker_set});
    }
    sync_count_ = 0;
    SendTimeSync();
    DoRead();
    MaybeWrite();
  }

  void QueueControl(const protocol::Message& message) {
    std::vector<uint8_t> bytes;
    std::string error;
    if (!protocol::EncodeTo(message, &bytes, &error)) {
      SetState(LinkState::kConnecting, "cannot encode " +
                                           std::string(protocol::MessageTypeName(
                                               protocol::TypeOf(message))) + ": " + error);
      return;
    }
    control_.push_back(std::move(bytes));
  }

  void SendTimeSync() {
    if (!connected_ || stopping_) return;
    protocol::TimeSyncRequest request;
    request.client_send_t_ns = SteadyNowNs();
    if (have_offset_) {
      request.offset_estimate_ns = best_offset_ns_;
      request.round_trip_estimate_ns = best_rtt_ns_;
    }
    QueueControl(request);
    MaybeWrite();
    // A quick burst at start-up, then once a second.
    ++sync_count_;
    sync_timer_.expires_after(sync_count_ < 5 ? std::chrono::milliseconds(50)
                                              : std::chrono::milliseconds(1000));
    sync_timer_.async_wait([this](boost::system::error_code ec) {
      if (!ec) SendTimeSync();
    });
  }

  // Gathers control messages first, then up to kFramesPerWrite frames, into one write.
  void MaybeWrite() {
    if (!connected_ || writing_ || stopping_) return;
    auto tx = std::make_shared<std::vector<uint8_t>>();
    std::vector<uint8_t>& out = *tx;
    uint64_t tx_frames = 0;
    for (auto& bytes : control_) out.insert(out.end(), bytes.begin(), bytes.end());
    control_.clear();
    bool writes_eos = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (size_t n = 0; n < kFramesPerWrite && !frames_.empty(); ++n) {
        if (protocol::EncodeTo(frames_.front(), &out)) ++tx_frames;
        frames_.pop_front();
      }
      if (frames_.empty() && finish_requested_ && !eos_queued_) {
        protocol::EncodeTo(protocol::EndOfStream{eos_frames_}, &out);
        eos_queued_ = writes_eos = true;
      }
    }
    if (out.empty()) return;
    writing_ = true;
    asio::async_write(socket_, asio::buffer(out),
                      [this, tx, tx_frames, writes_eos, gen = generation_](
                          boost::system::error_code ec, size_t) {
                        if (gen != generation_) return;  // an older connection's write
                        writing_ = false;
                        if (ec) {
                          std::lock_guard<std::mutex> lock(mu_);
                          eos_queued_ = false;
                        }
                        if (ec) return OnIoError("send failed: " + ec.message());
                        {
                          std::lock_guard<std::mutex> lock(mu_);
                          stats_.frames_sent += tx_frames;
                          if (writes_eos) eos_written_ = true;
                        }
                        if (writes_eos) finished_cv_.notify_all();
                        MaybeWrite();
                      });
  }

  void DoRead() {
    socket_.async_read_some(asio::buffer(read_buffer_),
                            [this, gen = generation_](boost::system::error_code ec, size_t n) {
                              if (gen != generation_) return;
                              if (ec) return OnIoError(ec == asio::error::eof
                                                           ? "server closed the connection"
                                                           : "receive failed: " + ec.message());
                              rx_.insert(rx_.end(), read_buffer_.begin(), read_buffer_.begin() + n);
                              if (ParseReceived()) DoRead();
                            });
  }

  // Returns false when the connection was given up.
  bool ParseReceived() {
    size_t used = 0;
    while (true) {
      protocol::DecodeResult r = protocol::Decode(rx_.data() + used, rx_.size() - used);
      if (r.status == DecodeStatus::kNeedMore) break;
      if (r.status == DecodeStatus::kBad) {
        OnIoError("bad data from the server: " + r.error);
        return false;
      }
      used += r.bytes_consumed;
      if (!Handle(r.message)) return false;
    }
    rx_.erase(rx_.begin(), rx_.begin() + static_cast<std::ptrdiff_t>(used));
    return true;
  }

  bool Handle(const protocol::Message& message) {
    if (const auto* reply = std::get_if<protocol::TimeSyncReply>(&message)) {
      OnTimeSync(*reply, SteadyNowNs());
    } else if (const auto* set = std::get_if<protocol::MarkerSetMessage>(&message)) {
      std::lock_guard<std::mutex> lock(mu_);
      server_marker_set_ = set->marker_set;
    } else if (const auto* status = std::get_if<protocol::StatusMessage>(&message)) {
      if (status->code == protocol::StatusCode::kMarkerSetAlreadyInitialized) {
        SetState(LinkState::kConnected, "marker set already initialized by " + status->text);
      }
    } else if (const auto* error = std::get_if<protocol::ErrorMessage>(&message)) {
      const bool fatal = error->code == protocol::ErrorCode::kBadToken ||
                         error->code == protocol::ErrorCode::kVersionMismatch;
      const std::string text = std::string("server error (") +
                               protocol::ErrorCodeName(error->code) + "): " + error->text;
      if (fatal) {
        refused_ = true;
        CloseSocket();
        SetState(LinkState::kRefused, text);
        finished_cv_.notify_all();
        return false;
      }
      OnIoError(text);
      return false;
    }
    return true;
  }

  void OnTimeSync(const protocol::TimeSyncReply& r, int64_t t3) {
    const int64_t rtt = (t3 - r.client_send_t_ns) - (r.server_send_t_ns - r.server_receive_t_ns);
    const int64_t offset =
        ((r.server_receive_t_ns - r.client_send_t_ns) + (r.server_send_t_ns - t3)) / 2;
    samples_.push_back({rtt, offset});
    if (samples_.size() > kSyncSamples) samples_.pop_front();
    const auto best = *std::min_element(samples_.begin(), samples_.end());
    best_rtt_ns_ = best.first;
    best_offset_ns_ = best.second;
    have_offset_ = true;
    std::lock_guard<std::mutex> lock(mu_);
    stats_.clock_offset_ms = best_offset_ns_ * 1e-6;
    stats_.round_trip_ms = best_rtt_ns_ * 1e-6;
  }

  void OnIoError(const std::string& reason) {
    if (stopping_ || !connected_) return;
    Retry(reason);
  }

  void CloseSocket() {
    connected_ = false;
    writing_ = false;
    boost::system::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
  }

  const ServerLinkOptions options_;
  asio::io_context io_;
  tcp::socket socket_;
  tcp::resolver resolver_{io_};
  boost::system::error_code resolve_error_;
  asio::steady_timer retry_timer_;
  asio::steady_timer sync_timer_;
  std::thread thread_;
  std::atomic<bool> kick_pending_{false};

  // Network thread only.
  bool stopping_ = false, connected_ = false, writing_ = false, refused_ = false;
  bool ever_connected_ = false, have_offset_ = false;
  std::chrono::milliseconds backoff_ = kMinBackoff;
  std::array<uint8_t, 65536> read_buffer_{};
  std::vector<uint8_t> rx_;
  uint64_t generation_ = 0;  // of the current connection; stale handlers compare and return
  std::deque<std::vector<uint8_t>> control_;
  std::deque<std::pair<int64_t, int64_t>> samples_;  // (round trip, offset) ns
  int64_t best_offset_ns_ = 0, best_rtt_ns_ = 0;
  int sync_count_ = 0;

  // Shared with callers.
  mutable std::mutex mu_;
  std::condition_variable finished_cv_;
  std::deque<protocol::Frame2D> frames_;
  ServerLinkStats stats_;
  std::optional<MarkerSet> server_marker_set_;
  bool finish_requested_ = false, eos_queued_ = false, eos_written_ = false;
  uint64_t eos_frames_ = 0;
};

ServerLink::ServerLink(ServerLinkOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
ServerLink::~ServerLink() { impl_->Stop(); }
void ServerLink::Start() { impl_->Start(); }
void ServerLink::SendFrame(protocol::Frame2D frame) { impl_->SendFrame(std::move(frame)); }
bool ServerLink::FinishStream(uint64_t frames_sent, std::chrono::milliseconds timeout) {
  return impl_->FinishStream(frames_sent, timeout);
}
ServerLinkStats ServerLink::Stats() const { return impl_->Stats(); }
std::optional<MarkerSet> ServerLink::ServerMarkerSet() const { return impl_->ServerMarkerSet(); }

}  // namespace mocap
