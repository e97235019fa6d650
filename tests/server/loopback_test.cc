// The server over real loopback TCP (port 0), with in-process ServerLink clients and raw sockets.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "client/net/server_link.h"
#include "common/protocol/codec.h"
#include "server/mocap_server.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

namespace asio = boost::asio;
using namespace std::chrono_literals;

const std::vector<Eigen::Vector3d> kPoints = {
    {0, 0, 1}, {0.3, -0.2, 1.4}, {-0.4, 0.1, 0.6}, {0.2, 0.5, 1.1}, {-0.1, -0.6, 1.8}};

Camera RingCamera(int i, int n) {
  const double a = 2 * M_PI * i / n;
  return testing::LookAtCamera({5 * std::cos(a), 5 * std::sin(a), 2}, {0, 0, 1}, 500,
                               {-0.1, 0.02, 0, 0, 0});
}

MarkerSet Markers(const std::string& prefix = "M") {
  MarkerSet s;
  for (size_t i = 0; i < kPoints.size(); ++i) s.names.push_back(prefix + std::to_string(i));
  return s;
}

protocol::Frame2D Project(const Camera& cam, uint32_t id, uint64_t sequence) {
  protocol::Frame2D f;
  f.camera_id = id;
  f.sequence = sequence;
  f.capture_t_ns = std::chrono::steady_clock::now().time_since_epoch().count();
  for (size_t m = 0; m < kPoints.size(); ++m) {
    const auto px = cam.ProjectToPixel(kPoints[m]);
    if (px) f.points.push_back({static_cast<int32_t>(m), px->x(), px->y(), 10.f});
  }
  return f;
}

// Collects the server's frames.
struct Collector {
  std::mutex mu;
  std::condition_variable cv;
  std::vector<Frame3D> frames;
  void Add(const Frame3D& f) {
    std::lock_guard<std::mutex> lock(mu);
    frames.push_back(f);
    cv.notify_all();
  }
  // Waits until some frame has `n` triangulated markers from `views` views.
  bool WaitFor(int n, int views, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mu);
    return cv.wait_for(lock, timeout, [&] {
      for (const Frame3D& f : frames) {
        if (f.triangulated() == n && f.views == views) return true;
      }
      return false;
    });
  }
};

struct Fixture {
  explicit Fixture(ServerOptions options = Defaults()) : server(options) {
    server.SetFrameCallback([this](const Frame3D& f) { collector.Add(f); });
    EXPECT_TRUE(server.Start().ok());
  }
  static ServerOptions Defaults() {
    ServerOptions o;
    o.bind_address = "127.0.0.1";
    o.port = 0;
    o.quiet = true;
    o.sync.mode = SyncMode::kSequence;
    o.network_threads = 2;  // sessions on strands across threads: what TSan must see race-free
    o.sync.group_timeout_ns = 300'000'000;
    return o;
  }
  ServerLinkOptions Link(int i, int n) {
    ServerLinkOptions o;
    o.port = server.port();
    o.client_name = "cam" + std::to_string(i);
    o.camera_id = static_cast<uint32_t>(i);
    o.calibration = RingCamera(i, n);
    return o;
  }
  // The collector is declared first so that it outlives the server, whose pipeline thread calls
  // into it until the server is destroyed.
  Collector collector;
  MocapServer server;
};

bool WaitConnected(const ServerLink& link) {
  for (int i = 0; i < 200; ++i) {
    if (link.Stats().state == LinkState::kConnected) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

// A blocking raw TCP client.
struct RawClient {
  asio::io_context io;
  asio::ip::tcp::socket socket{io};
  explicit RawClient(uint16_t port) { socket.connect({asio::ip::make_address("127.0.0.1"), port}); }
  void Send(const std::vector<uint8_t>& bytes) { asio::write(socket, asio::buffer(bytes)); }
  void Send(const protocol::Message& m) { Send(protocol::Encode(m)); }
  // Reads until an Error arrives or the server closes; returns the Error if one came.
  std::optional<protocol::ErrorMessage> ReadError() {
    std::vector<uint8_t> rx;
    std::array<uint8_t, 4096> buffer;
    while (true) {
      boost::system::error_code ec;
      const size_t n = socket.read_some(asio::buffer(buffer), ec);
      if (ec) return std::nullopt;
      rx.insert(rx.end(), buffer.begin(), buffer.begin() + n);
      size_t used = 0;
      while (true) {
        auto r = protocol::Decode(rx.data() + used, rx.size() - used);
        if (r.status != protocol::DecodeStatus::kComplete) break;
        used += r.bytes_consumed;
        if (auto* e = std::get_if<protocol::ErrorMessage>(&r.message)) return *e;
      }
      rx.erase(rx.begin(), rx.begin() + used);
    }
  }
};

TEST(Loopback, ThreeClientsTriangulateKnownPoints) {
  ServerOptions o = Fixture::Defaults();
  o.sync.expect_cameras = 3;  // no early release while a client is still connecting
  // Every group has all three views unless one client stalls for longer than this: 300 ms was
  // not enough once on a machine loaded by two builds (4 full groups of 10).
  o.sync.group_timeout_ns = 2'000'000'000;
  Fixture fx(o);
  std::vector<std::unique_ptr<ServerLink>> links;
  for (int i = 0; i < 3; ++i) {
    ServerLinkOptions o = fx.Link(i, 3);
    if (i == 0) o.offered_marker_set = Markers();
    links.push_back(std::make_unique<ServerLink>(o));
    links.back()->Start();
  }
  for (auto& l : links) ASSERT_TRUE(WaitConnected(*l));
  for (uint64_t seq = 0; seq < 10; ++seq) {
    for (int i = 0; i < 3; ++i) links[i]->SendFrame(Project(RingCamera(i, 3), i, seq));
    std::this_thread::sleep_for(2ms);
  }
  for (auto& l : links) EXPECT_TRUE(l->FinishStream(10, 2s));
  ASSERT_TRUE(fx.collector.WaitFor(5, 3, 3s));
  std::lock_guard<std::mutex> lock(fx.collector.mu);
  int full = 0;
  for (const Frame3D& f : fx.collector.frames) {
    if (f.views != 3) continue;
    ++full;
    ASSERT_EQ(f.markers.size(), kPoints.size());
    for (size_t m = 0; m < kPoints.size(); ++m) {
      ASSERT_TRUE(f.markers[m].position_m);
      EXPECT_LT((*f.markers[m].position_m - kPoints[m]).norm(), 1e-6);
      EXPECT_EQ(f.markers[m].camera_slots.size(), 3u);
    }
  }
  EXPECT_GE(full, 8);
  EXPECT_EQ(links[1]->ServerMarkerSet(), Markers());
}

TEST(Loopback, GarbageFromOneClientDoesNotStopTheOthers) {
  Fixture fx;
  std::vector<std::unique_ptr<ServerLink>> links;
  for (int i = 0; i < 2; ++i) {
    links.push_back(std::make_unique<ServerLink>(fx.Link(i, 3)));
    links.back()->Start();
  }
  for (auto& l : links) ASSERT_TRUE(WaitConnected(*l));
  RawClient bad(fx.server.port());
  bad.Send(protocol::Hello{"cam2", 2, protocol::kProtocolVersion, ""});
  bad.Send(protocol::Calibration{RingCamera(2, 3)});
  bad.Send(Project(RingCamera(2, 3), 2, 0));
  std::this_thread::sleep_for(100ms);  // cam2 registered and waiting in group 0
  for (int i = 0; i < 2; ++i) links[i]->SendFrame(Project(RingCamera(i, 3), i, 0));
  ASSERT_TRUE(fx.collector.WaitFor(5, 3, 3s));  // the bad client's first frame was used
  bad.Send(std::vector<uint8_t>{'G', 'A', 'R', 'B', 'A', 'G', 'E', '!', 0, 0, 0, 0});
  const auto error = bad.ReadError();
  ASSERT_TRUE(error);
  EXPECT_EQ(error->code, protocol::ErrorCode::kMalformed);
  for (uint64_t seq = 1; seq < 5; ++seq) {
    for (int i = 0; i < 2; ++i) links[i]->SendFrame(Project(RingCamera(i, 3), i, seq));
  }
  EXPECT_TRUE(fx.collector.WaitFor(5, 2, 3s));
}

TEST(Loopback, HandshakeOrderIsEnforced) {
  Fixture fx;
  RawClient c(fx.server.port());
  c.Send(Project(RingCamera(0, 3), 0, 0));
  const auto error = c.ReadError();
  ASSERT_TRUE(error);
  EXPECT_EQ(error->code, protocol::ErrorCode::kOutOfOrder);
  EXPECT_NE(error->text.find("Frame2D"), std::string::npos) << error->text;
}

TEST(Loopback, VersionMismatchGetsAnErrorNamingBoth) {
  Fixture fx;
  RawClient c(fx.server.port());
  std::vector<uint8_t> hello = protocol::Encode(protocol::Hello{"old", 0, 1, ""});
  hello[4] = 1;  // header version 1 (before merged blobs)
  c.Send(hello);
  const auto error = c.ReadError();
  ASSERT_TRUE(error);
  EXPECT_EQ(error->code, protocol::ErrorCode::kVersionMismatch);
  EXPECT_NE(error->text.find("version 1"), std::string::npos) << error->text;
  EXPECT_NE(error->text.find("speaks 2"), std::string::npos) << error->text;
}

TEST(Loopback, WrongTokenIsRefusedAndNoTokenIsLogged) {
  ServerOptions o = Fixture::Defaults();
  o.access_token = "sesame-4711";
  o.quiet = false;  // the log is what is checked
  ::testing::internal::CaptureStderr();
  std::string log;
  {
    Fixture fx(o);
    ServerLinkOptions lo = fx.Link(0, 3);
    lo.access_token = "guess-0815";
    ServerLink link(lo);
    link.Start();
    for (int i = 0; i < 200 && link.Stats().state != LinkState::kRefused; ++i) {
      std::this_thread::sleep_for(10ms);
    }
    EXPECT_EQ(link.Stats().state, LinkState::kRefused);
    EXPECT_NE(link.Stats().last_error.find("token"), std::string::npos) << link.Stats().last_error;
    EXPECT_EQ(link.Stats().last_error.find("sesame-4711"), std::string::npos);
    lo.access_token = "sesame-4711";
    ServerLink good(lo);
    good.Start();
    EXPECT_TRUE(WaitConnected(good));
  }
  log = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(log.find("token"), std::string::npos) << "the refusal is logged:\n" << log;
  EXPECT_EQ(log.find("sesame-4711"), std::string::npos) << log;
  EXPECT_EQ(log.find("guess-0815"), std::string::npos) << log;
}

TEST(Loopback, FirstMarkerSetWins) {
  Fixture fx;
  ServerLinkOptions a = fx.Link(0, 3), b = fx.Link(1, 3);
  a.offered_marker_set = Markers("A");
  b.offered_marker_set = Markers("B");
  ServerLink first(a);
  first.Start();
  ASSERT_TRUE(WaitConnected(first));
  for (int i = 0; i < 200 && !first.ServerMarkerSet(); ++i) std::this_thread::sleep_for(10ms);
  ServerLink second(b);
  second.Start();
  for (int i = 0; i < 200 && !second.ServerMarkerSet(); ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(first.ServerMarkerSet(), Markers("A"));
  EXPECT_EQ(second.ServerMarkerSet(), Markers("A"));
  EXPECT_EQ(fx.server.marker_set(), Markers("A"));
  for (int i = 0; i < 200 && second.Stats().last_error.empty(); ++i)
    std::this_thread::sleep_for(10ms);
  EXPECT_NE(second.Stats().last_error.find("cam0"), std::string::npos) << second.Stats().last_error;
}

TEST(Loopback, SixteenClients) {
  ServerOptions o = Fixture::Defaults();
  o.marker_set = Markers();
  o.sync.expect_cameras = 16;
  Fixture fx(o);
  constexpr int kClients = 16;
  std::vector<std::unique_ptr<ServerLink>> links;
  for (int i = 0; i < kClients; ++i) {
    links.push_back(std::make_unique<ServerLink>(fx.Link(i, kClients)));
    links.back()->Start();
  }
  for (auto& l : links) ASSERT_TRUE(WaitConnected(*l));
  for (uint64_t seq = 0; seq < 5; ++seq) {
    for (int i = 0; i < kClients; ++i)
      links[i]->SendFrame(Project(RingCamera(i, kClients), i, seq));
  }
  EXPECT_TRUE(fx.collector.WaitFor(5, kClients, 3s));
  EXPECT_EQ(links[3]->ServerMarkerSet(), Markers());
}

TEST(Loopback, SilentClientTimesOut) {
  ServerOptions o = Fixture::Defaults();
  o.handshake_timeout = 200ms;
  Fixture fx(o);
  RawClient c(fx.server.port());
  const auto error = c.ReadError();
  ASSERT_TRUE(error);
  EXPECT_NE(error->text.find("no Hello"), std::string::npos) << error->text;
}

TEST(Loopback, ExitWhenDoneAfterEndOfStream) {
  Fixture fx;
  ServerLink link(fx.Link(0, 3));
  link.Start();
  ASSERT_TRUE(WaitConnected(link));
  EXPECT_FALSE(fx.server.AllCamerasDone());
  ASSERT_TRUE(link.FinishStream(0, 2s));
  bool done = false;
  for (int i = 0; i < 200 && !done; ++i) {
    done = fx.server.AllCamerasDone();
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(done);
}

}  // namespace
}  // namespace mocap
