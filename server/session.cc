#include "server/session.h"

#include "common/protocol/codec.h"
#include "server/pipeline.h"

namespace mocap {

namespace asio = boost::asio;
using protocol::DecodeStatus;
using protocol::ErrorCode;

Session::Session(asio::ip::tcp::socket socket, SessionHost* host, SessionOptions options)
    : socket_(std::move(socket)),
      handshake_timer_(socket_.get_executor()),
      host_(host),
      options_(options),
      read_buffer_(64 * 1024) {
  boost::system::error_code ec;
  const auto remote = socket_.remote_endpoint(ec);
  address_ = ec ? std::string("unknown address")
                : remote.address().to_string() + ":" + std::to_string(remote.port());
  socket_.set_option(asio::ip::tcp::no_delay(true), ec);
}

std::string Session::Describe() const {
  return name_.empty() ? "client " + address_ : "client '" + name_ + "' (" + address_ + ")";
}

void Session::Start() {
  auto self = shared_from_this();
  asio::dispatch(socket_.get_executor(), [this, self] {
    handshake_timer_.expires_after(options_.handshake_timeout);
    handshake_timer_.async_wait([this, self](boost::system::error_code ec) {
      if (ec || closed_) return;
      if (state_ == State::kAwaitHello || state_ == State::kAwaitCalibration) {
        Fail(ErrorCode::kOutOfOrder, state_ == State::kAwaitHello
                                         ? "no Hello within the handshake timeout"
                                         : "no Calibration within the handshake timeout");
      }
    });
    DoRead();
  });
}

void Session::DoRead() {
  auto self = shared_from_this();
  socket_.async_read_some(asio::buffer(read_buffer_),
                          [this, self](boost::system::error_code ec, size_t n) {
                            if (closed_) return;
                            if (ec) {
                              if (ec != asio::error::operation_aborted) {
                                if (state_ != State::kEnded) {
                                  host_->Log(Describe() + ": connection lost (" +
                                             (ec == asio::error::eof ? std::string("closed by peer")
                                                                     : ec.message()) + ")");
                                }
                              }
                              return Shutdown();
                            }
                            OnBytes(n);
                          });
}

void Session::OnBytes(size_t n) {
  rx_.insert(rx_.end(), read_buffer_.begin(), read_buffer_.begin() + static_cast<ptrdiff_t>(n));
  size_t used = 0;
  while (state_ != State::kClosing) {
    protocol::DecodeResult r = protocol::Decode(rx_.data() + used, rx_.size() - used);
    if (r.status == DecodeStatus::kNeedMore) break;
    if (r.status == DecodeStatus::kBad) {
      Fail(r.error_code, r.error);
      return;
    }
    used += r.bytes_consumed;
    if (!Handle(r.message)) return;
  }
  rx_.erase(rx_.begin(), rx_.begin() + static_cast<ptrdiff_t>(used));
  if (state_ != State::kClosing) DoRead();
}

bool Session::Handle(protocol::Message& message) {
  const int64_t now = SteadyNowNs();
  last_message_t_ns_ = now;
  if (auto* sync = std::get_if<protocol::TimeSyncRequest>(&message)) {
    if (state_ == State::kAwaitHello) return Fail(ErrorCode::kOutOfOrder, "TimeSyncRequest before Hello");
    OnTimeSync(*sync, now);
    return true;
  }
  switch (state_) {
    case State::kAwaitHello:
      if (auto* hello = std::get_if<protocol::Hello>(&message)) return OnHello(*hello);
      break;
    case State::kAwaitCalibration:
      if (auto* c = std::get_if<protocol::Calibration>(&message)) return OnCalibration(*c);
      break;
    case State::kStreaming:
      if (auto* frame = std::get_if<protocol::Frame2D>(&message)) {
        host_->OnFrame(slot_, std::move(*frame), clock_offset_ns_);
        return true;
      }
      if (auto* set = std::get_if<protocol::MarkerSetMessage>(&message)) {
        OnMarkerSet(*set);
        return true;
      }
      if (std::holds_alternative<protocol::EndOfStream>(message)) {
        state_ = State::kEnded;
        host_->OnEndOfStream(slot_);
        host_->Log(Describe() + ": end of stream");
        return true;
      }
      if (auto* control = std::get_if<protocol::Control>(&message)) return OnControl(*control);
      break;
    case State::kEnded:
      if (auto* control = std::get_if<protocol::Control>(&message)) return OnControl(*control);
      break;
    case State::kClosing:
      return false;
  }
  return Fail(ErrorCode::kOutOfOrder,
              std::string(protocol::MessageTypeName(protocol::TypeOf(message))) +
                  " out of order (session order: Hello, Calibration, MarkerSet, Frame2D..., "
                  "EndOfStream)");
}

bool Session::OnControl(const protocol::Control& control) {
  const std::string reply = host_->OnControl(control.command, Describe());
  host_->Log(Describe() + ": control: " + reply);
  QueueWrite(protocol::StatusMessage{protocol::StatusCode::kInfo,
                                     reply.substr(0, protocol::kMaxTextBytes)});
  return true;
}

bool Session::OnHello(const protocol::Hello& hello) {
  if (hello.protocol_version != protocol::kProtocolVersion) {
    return Fail(ErrorCode::kVersionMismatch,
                "protocol version mismatch: client speaks version " +
                    std::to_string(hello.protocol_version) + ", server speaks " +
                    std::to_string(protocol::kProtocolVersion));
  }
  name_ = hello.client_name.empty() ? address_ : hello.client_name;
  if (!host_->access_token().empty() && hello.access_token != host_->access_token()) {
    return Fail(ErrorCode::kBadToken, hello.access_token.empty() ? "this server needs a --token"
                                                                 : "wrong access token");
  }
  state_ = State::kAwaitCalibration;
  return true;
}

bool Session::OnCalibration(const protocol::Calibration& calibration) {
  const Camera camera_m = calibration.camera.InUnits(LengthUnit::kMetre);
  StatusOr<int> slot = host_->RegisterCamera(name_, camera_m, shared_from_this());
  if (!slot.ok()) return Fail(ErrorCode::kOutOfOrder, slot.error());
  slot_ = *slot;
  state_ = State::kStreaming;
  handshake_timer_.cancel();
  host_->Log(Describe() + ": calibrated, streaming");
  CheckIdle();
  if (auto set = host_->CurrentMarkerSet()) QueueWrite(protocol::MarkerSetMessage{*set});
  return true;
}

void Session::OnMarkerSet(const protocol::MarkerSetMessage& message) {
  const auto owner = host_->OfferMarkerSet(message.marker_set, name_);
  if (!owner) return;  // accepted: the host broadcasts it to every session, this one included
  host_->Log(Describe() + ": marker set ignored, already initialized by " + *owner);
  QueueWrite(protocol::StatusMessage{protocol::StatusCode::kMarkerSetAlreadyInitialized, *owner});
  if (auto set = host_->CurrentMarkerSet()) QueueWrite(protocol::MarkerSetMessage{*set});
}

void Session::OnTimeSync(const protocol::TimeSyncRequest& request, int64_t receive_t_ns) {
  if (request.offset_estimate_ns != protocol::kNoEstimate) {
    clock_offset_ns_ = request.offset_estimate_ns;
  } else {
    // Without the client's NTP estimate: t1 - t0 overstates the offset by the one-way delay.
    const int64_t bound = receive_t_ns - request.client_send_t_ns;
    if (!fallback_offset_ns_ || bound < *fallback_offset_ns_) fallback_offset_ns_ = bound;
    clock_offset_ns_ = *fallback_offset_ns_;
  }
  QueueWrite(protocol::TimeSyncReply{request.client_send_t_ns, receive_t_ns, SteadyNowNs()});
}

bool Session::Fail(ErrorCode code, const std::string& reason) {
  host_->Log(Describe() + ": closing session: " + reason);
  Close(protocol::ErrorMessage{code, reason.substr(0, protocol::kMaxTextBytes)});
  state_ = State::kClosing;
  return false;
}

void Session::Send(protocol::Message message) {
  auto self = shared_from_this();
  asio::post(socket_.get_executor(), [this, self, m = std::move(message)] {
    if (!closed_ && state_ != State::kClosing) QueueWrite(m);
  });
}

void Session::Close(std::optional<protocol::ErrorMessage> error) {
  auto self = shared_from_this();
  asio::dispatch(socket_.get_executor(), [this, self, error] {
    if (closed_) return;
    state_ = State::kClosing;
    if (error) QueueWrite(*error);
    close_after_writes_ = true;
    if (writes_.empty()) Shutdown();
  });
}

void Session::Abort() {
  auto self = shared_from_this();
  asio::dispatch(socket_.get_executor(), [this, self] { Shutdown(); });
}

void Session::QueueWrite(const protocol::Message& message) {
  if (closed_) return;
  if (writes_.size() >= options_.write_queue_capacity) {
    host_->Log(Describe() + ": closing session: the client does not read (write queue full)");
    return Shutdown();
  }
  auto bytes = std::make_shared<std::vector<uint8_t>>();
  if (!protocol::EncodeTo(message, bytes.get())) return;
  writes_.push_back(std::move(bytes));
  if (writes_.size() == 1) DoWrite();
}

void Session::DoWrite() {
  auto self = shared_from_this();
  asio::async_write(socket_, asio::buffer(*writes_.front()),
                    [this, self](boost::system::error_code ec, size_t) {
                      if (closed_) return;
                      if (ec) return Shutdown();
                      writes_.pop_front();
                      if (!writes_.empty()) return DoWrite();
                      if (close_after_writes_) Shutdown();
                    });
}

void Session::CheckIdle() {
  // The handshake timer serves again: it is free once the session streams.
  auto self = shared_from_this();
  handshake_timer_.expires_after(std::chrono::seconds(1));
  handshake_timer_.async_wait([this, self](boost::system::error_code ec) {
    if (ec || closed_ || state_ != State::kStreaming) return;
    const auto idle = std::chrono::nanoseconds(SteadyNowNs() - last_message_t_ns_);
    if (idle > options_.idle_timeout) {
      Fail(ErrorCode::kOutOfOrder,
           "no complete message for " +
               std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(idle).count()) +
               " ms (idle timeout " + std::to_string(options_.idle_timeout.count()) + " ms)");
      return;
    }
    CheckIdle();
  });
}

void Session::Shutdown() {
  if (closed_) return;
  closed_ = true;
  state_ = State::kClosing;
  boost::system::error_code ignored;
  handshake_timer_.cancel();
  socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  socket_.close(ignored);
  if (slot_ >= 0) host_->UnregisterCamera(slot_, false);
  host_->OnSessionClosed(this);
}

}  // namespace mocap
