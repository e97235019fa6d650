#include "server/mocap_server.h"

#include <boost/asio.hpp>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "common/protocol/codec.h"
#include "server/pipeline.h"
#include "server/session.h"

namespace mocap {

namespace asio = boost::asio;
using asio::ip::tcp;

class MocapServer::Impl : public SessionHost {
 public:
  explicit Impl(ServerOptions options)
      : options_(std::move(options)),
        acceptor_(asio::make_strand(io_)),
        pipeline_(PipelineOptions{options_.sync, options_.pipeline_queue_capacity,
                                  options_.recorder, options_.live_filter}) {
    if (options_.marker_set) {
      marker_set_ = options_.marker_set;
      marker_set_owner_ = "the server (--markers)";
      pipeline_.Push(Pipeline::MarkerSetDefined{*marker_set_});
      const int posed = marker_set_->PosedCount();
      Log("marker set of " + std::to_string(marker_set_->size()) + " markers from --markers" +
          (posed > 0 ? ", " + std::to_string(posed) + " of them in its pose" : ""));
    }
  }

  Status Start() {
    boost::system::error_code ec;
    const auto address = asio::ip::make_address(options_.bind_address, ec);
    const std::string where = options_.bind_address + ":" + std::to_string(options_.port);
    if (ec) return Error{"--bind " + options_.bind_address + ": not an IP address"};
    const tcp::endpoint endpoint(address, options_.port);
    acceptor_.open(endpoint.protocol(), ec);
    if (!ec) acceptor_.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) acceptor_.bind(endpoint, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) return Error{"cannot listen on " + where + ": " + ec.message()};
    port_ = acceptor_.local_endpoint().port();
    pipeline_.Start();
    DoAccept();
    for (int i = 0; i < std::max(1, options_.network_threads); ++i) {
      threads_.emplace_back([this] { io_.run(); });
    }
    started_ = true;
    return OkStatus();
  }

  void Stop() {
    if (!started_ || stopped_) return;
    stopped_ = true;
    asio::post(acceptor_.get_executor(), [this] {
      boost::system::error_code ignored;
      acceptor_.close(ignored);
    });
    std::vector<std::shared_ptr<Session>> sessions;
    {
      std::lock_guard<std::mutex> lock(mu_);
      sessions.assign(sessions_.begin(), sessions_.end());
    }
    for (auto& s : sessions) s->Abort();
    // Sessions close on their strands; then the io_context runs out of work.
    for (auto& t : threads_) t.join();
    threads_.clear();
    pipeline_.Stop();
  }

  uint16_t port() const { return port_; }
  Pipeline& pipeline() { return pipeline_; }
  const Pipeline& pipeline() const { return pipeline_; }

  std::optional<MarkerSet> CurrentMarkerSet() const override {
    std::lock_guard<std::mutex> lock(mu_);
    return marker_set_;
  }

  std::vector<NamedCamera> Cameras() const {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<NamedCamera> by_slot(cameras_.size());
    for (const auto& [name, c] : cameras_) by_slot[c.slot] = NamedCamera{name, c.camera_m};
    return by_slot;
  }

  bool AllCamerasDone() const {
    std::lock_guard<std::mutex> lock(mu_);
    if (cameras_.empty()) return false;
    const auto now = std::chrono::steady_clock::now();
    for (const auto& [name, c] : cameras_) {
      if (c.ended) continue;
      if (c.session || now - c.left_at < options_.drop_grace) return false;
    }
    return true;
  }

  // SessionHost.
  const std::string& access_token() const override { return options_.access_token; }

  StatusOr<int> RegisterCamera(const std::string& name, const Camera& camera_m,
                               const std::shared_ptr<Session>& session) override {
    int slot = 0;
    {
      std::lock_guard<std::mutex> lock(mu_);
      auto it = cameras_.find(name);
      if (it != cameras_.end() && it->second.session) {
        return Error{"a camera named '" + name + "' is already connected"};
      }
      if (it == cameras_.end()) {
        it = cameras_.emplace(name, CameraEntry{}).first;
        it->second.slot = static_cast<int>(cameras_.size()) - 1;
      }
      it->second.session = session;
      it->second.camera_m = camera_m;
      it->second.ended = false;
      slot = it->second.slot;
    }
    pipeline_.Push(Pipeline::CameraJoined{slot, name, camera_m});
    return slot;
  }

  void UnregisterCamera(int slot, bool) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& [name, c] : cameras_) {
        if (c.slot == slot) {
          c.session.reset();
          c.left_at = std::chrono::steady_clock::now();
        }
      }
    }
    pipeline_.Push(Pipeline::CameraLeft{slot});
  }

  std::optional<std::string> OfferMarkerSet(const MarkerSet& set,
                                            const std::string& camera) override {
    std::vector<std::shared_ptr<Session>> sessions;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (marker_set_) return marker_set_owner_;
      marker_set_ = set;
      marker_set_owner_ = camera;
      for (const auto& [name, c] : cameras_) {
        if (c.session) sessions.push_back(c.session);
      }
    }
    pipeline_.Push(Pipeline::MarkerSetDefined{set});
    Log("marker set of " + std::to_string(set.size()) + " markers initialized by " + camera);
    for (auto& s : sessions) {
      s->Send(protocol::StatusMessage{protocol::StatusCode::kOk,
                                      "marker set initialized by " + camera});
      s->Send(protocol::MarkerSetMessage{set});
    }
    return std::nullopt;
  }

  void OnFrame(int slot, protocol::Frame2D frame, int64_t clock_offset_ns) override {
    pipeline_.Push(Pipeline::FrameArrived{slot, std::move(frame), clock_offset_ns, SteadyNowNs()});
  }

  void OnEndOfStream(int slot) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& [name, c] : cameras_) {
        if (c.slot == slot) c.ended = true;
      }
    }
    pipeline_.Push(Pipeline::CameraLeft{slot});
  }

  std::string OnControl(protocol::ControlCommand command, const std::string& client) override {
    if (options_.recorder == nullptr) return "this server does not record (no --out)";
    if (command == protocol::ControlCommand::kStartRecording) {
      const bool was = options_.recorder->recording();
      options_.recorder->StartTake();
      return was ? "already recording" : "recording started by " + client;
    }
    const bool was = options_.recorder->recording();
    options_.recorder->StopTake();
    return was ? "recording stopped by " + client + ", exporting" : "not recording";
  }

  void OnSessionClosed(const Session* session) override {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto it = sessions_.begin(); it != sessions_.end(); ++it) {
      if (it->get() == session) {
        sessions_.erase(it);
        break;
      }
    }
  }

  void Log(const std::string& line) override {
    if (options_.quiet) return;
    std::lock_guard<std::mutex> lock(log_mu_);
    std::cerr << ("mocap-server: " + line + "\n") << std::flush;  // one write: other threads log too
  }

 private:
  struct CameraEntry {
    int slot = 0;
    Camera camera_m;
    std::shared_ptr<Session> session;  // null while disconnected
    bool ended = false;
    std::chrono::steady_clock::time_point left_at;
  };

  void DoAccept() {
    acceptor_.async_accept(asio::make_strand(io_), [this](boost::system::error_code ec,
                                                          tcp::socket socket) {
      if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
      if (!ec) Admit(std::move(socket));
      DoAccept();
    });
  }

  void Admit(tcp::socket socket) {
    auto session = std::make_shared<Session>(
        std::move(socket), this,
        // The idle bound after the handshake is the handshake bound: silent that long, gone.
        SessionOptions{options_.handshake_timeout, options_.handshake_timeout,
                       options_.session_write_queue_capacity});
    bool full = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      full = static_cast<int>(sessions_.size()) >= options_.max_clients;
      if (!full) sessions_.insert(session);
    }
    if (full) {
      Log(session->Describe() + ": refused, already " + std::to_string(options_.max_clients) +
          " clients");
      session->Close(protocol::ErrorMessage{protocol::ErrorCode::kTooManyClients,
                                            "the server already has its maximum of " +
                                                std::to_string(options_.max_clients) + " clients"});
      return;
    }
    session->Start();
  }

  const ServerOptions options_;
  asio::io_context io_;
  tcp::acceptor acceptor_;
  std::vector<std::thread> threads_;
  Pipeline pipeline_;
  uint16_t port_ = 0;
  bool started_ = false, stopped_ = false;

  mutable std::mutex mu_;
  std::set<std::shared_ptr<Session>> sessions_;
  std::map<std::string, CameraEntry> cameras_;
  std::optional<MarkerSet> marker_set_;
  std::string marker_set_owner_;
  std::mutex log_mu_;
};

MocapServer::MocapServer(ServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
MocapServer::~MocapServer() { Stop(); }
Status MocapServer::Start() { return impl_->Start(); }
uint16_t MocapServer::port() const { return impl_->port(); }
void MocapServer::Stop() { impl_->Stop(); }
std::shared_ptr<const Frame3D> MocapServer::LatestFrame() const {
  return impl_->pipeline().LatestFrame();
}
void MocapServer::SetFrameCallback(std::function<void(const Frame3D&)> callback) {
  impl_->pipeline().SetFrameCallback(std::move(callback));
}
ServerStats& MocapServer::stats() { return impl_->pipeline().stats(); }
std::optional<MarkerSet> MocapServer::marker_set() const { return impl_->CurrentMarkerSet(); }
bool MocapServer::AllCamerasDone() const { return impl_->AllCamerasDone(); }
std::vector<NamedCamera> MocapServer::Cameras() const { return impl_->Cameras(); }
double MocapServer::FrameRateHz() const { return impl_->pipeline().FrameRateHz(); }

}  // namespace mocap
