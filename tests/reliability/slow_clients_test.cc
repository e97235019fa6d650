// Issue 10, "a client that connects and sends nothing, or stops reading replies, or sends 1 byte
// a second: timeouts close it; nobody else is slowed down". A real mocap-server (--sync seq,
// --record) with two well-behaved mocap-client processes (120 degrees apart) streaming a static
// synthetic take at 100 fps while three raw-socket clients misbehave:
//   idle     connects and sends nothing          -> closed by the 5 s handshake timeout
//   trickle  sends its Hello 1 byte a second     -> closed by the 5 s handshake timeout
//   deaf     calibrates, then floods TimeSync requests and never reads the replies (2 KiB
//            receive buffer)                     -> closed when its write queue (256) is full
// Each is closed with a log line naming it; the good cameras' frames all arrive, are all
// triangulated, and keep arriving while the bad clients are connected.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "tests/reliability/process_harness.h"

namespace mocap::reliability {
namespace {

protocol::Calibration RawCalibration() {
  return protocol::Calibration{testing::LookAtCamera({0, -3, 2}, {0, 0, 1.1})};
}

TEST(SlowClients, TimeoutsCloseBadClientsAndTheOthersKeepStreaming) {
  Studio studio("slow_clients", 3);
  const std::string out = (studio.dir / "takes").string();
  const std::string stats = (studio.dir / "stats.json").string();
  Child server;
  server.Start(studio.ServerArgs(0, {"--sync", "seq", "--record", "--out", out, "--stats", stats,
                                     "--exit-when-done", "--expect-cameras", "2"}),
               studio.Log("server.log"));
  const int port = ListeningPort(server);
  ASSERT_GT(port, 0) << server.Log();
  Child cams[2];
  for (int i = 0; i < 2; ++i)
    cams[i].Start(studio.ClientArgs(port, i), studio.Log("cam" + std::to_string(i) + ".log"));
  ASSERT_TRUE(WaitForLog(server, "client 'cam1'", "calibrated, streaming", 5000ms)) << server.Log();

  const int64_t bad_start_ns = SteadyNs();
  RawClient idle(port);
  RawClient trickle(port);
  RawClient deaf(port, 2048);
  ASSERT_TRUE(idle.connected() && trickle.connected() && deaf.connected());
  std::atomic<bool> trickle_closed{false};
  std::thread trickler([&] {
    const auto hello =
        protocol::Encode(protocol::Hello{"trickle", 9, protocol::kProtocolVersion, ""});
    for (size_t i = 0; i < hello.size() && !trickle_closed; ++i) {
      if (!trickle.Write({hello[i]})) break;
      for (int k = 0; k < 10 && !trickle_closed; ++k) std::this_thread::sleep_for(100ms);
    }
  });
  ASSERT_TRUE(deaf.Send(protocol::Hello{"deaf", 8, protocol::kProtocolVersion, ""}));
  ASSERT_TRUE(deaf.Send(RawCalibration()));
  // Floods requests until the server closes the connection (a write then fails).
  std::vector<uint8_t> burst;
  for (int i = 0; i < 1000; ++i) {
    protocol::EncodeTo(protocol::TimeSyncRequest{i, protocol::kNoEstimate, protocol::kNoEstimate},
                       &burst);
  }
  bool deaf_closed = false;
  for (int i = 0; i < 2000 && !deaf_closed; ++i) deaf_closed = !deaf.Write(burst);
  const double deaf_s = (SteadyNs() - bad_start_ns) * 1e-9;
  EXPECT_TRUE(deaf_closed) << "2 million unread replies and still open";

  EXPECT_TRUE(idle.WaitClosed(8000ms));
  const double idle_s = (SteadyNs() - bad_start_ns) * 1e-9;
  EXPECT_TRUE(trickle.WaitClosed(3000ms));
  const double trickle_s = (SteadyNs() - bad_start_ns) * 1e-9;
  trickle_closed = true;
  trickler.join();
  const int64_t bad_end_ns = SteadyNs();
  std::cout << "closed after: deaf " << deaf_s << " s, idle " << idle_s << " s, trickle "
            << trickle_s << " s\n";

  const std::string log = server.Log();
  EXPECT_NE(log.find("no Hello within the handshake timeout"), std::string::npos) << log;
  EXPECT_NE(log.find("client 'deaf'"), std::string::npos) << log;
  EXPECT_NE(log.find("the client does not read (write queue full)"), std::string::npos) << log;
  // Two handshake timeouts (idle, trickle), each naming the client's address.
  EXPECT_EQ(CountLines(log, "client 127.0.0.1:", ": closing session: no Hello"), 2) << log;

  for (auto& cam : cams) {
    ASSERT_TRUE(cam.Wait(20000ms).has_value());
    EXPECT_TRUE(cam.ExitedOk()) << cam.Log();
  }
  ASSERT_TRUE(server.Wait(10000ms).has_value()) << server.Log();
  const nlohmann::json figures = ReadJson(stats);
  EXPECT_EQ(figures.value("frames_late", -1), 0) << figures.dump();
  EXPECT_EQ(figures.value("frames_dropped", -1), 0) << figures.dump();
  EXPECT_EQ(figures.value("groups_triangulated", -1), Studio::kFrames) << figures.dump();
  const auto takes = take::ListTakes(out);
  ASSERT_EQ(takes.size(), 1u) << server.Log();
  const auto journal = SummarizeJournal(takes[0]);
  ASSERT_TRUE(journal.has_value());
  for (const char* name : {"cam0", "cam1"}) {
    const auto& cam = journal->cameras.at(name);
    EXPECT_EQ(cam.views, static_cast<uint64_t>(Studio::kFrames)) << name;
    // While the bad clients were connected (about 5 s at 100 fps), this camera's frames kept
    // arriving: at least half the frames of that span, and never a 0.5 s hole.
    uint64_t during = 0;
    int64_t previous = 0, largest_gap_ns = 0;
    for (size_t k = 0; k < cam.arrival_ns.size(); ++k) {
      const int64_t t = cam.arrival_ns[k];
      if (t >= bad_start_ns && t <= bad_end_ns) {
        ++during;
        if (previous != 0) largest_gap_ns = std::max(largest_gap_ns, t - previous);
        previous = t;
      }
    }
    const double span_s = (bad_end_ns - bad_start_ns) * 1e-9;
    std::cout << name << ": " << during << " frames in the " << span_s
              << " s the bad clients were open, largest gap " << largest_gap_ns * 1e-6 << " ms\n";
    EXPECT_GT(during, static_cast<uint64_t>(span_s * Studio::kRateHz / 2)) << name;
    EXPECT_LT(largest_gap_ns, 500'000'000) << name;
  }
}

// After the handshake the session's idle bound (5 s without a complete message) closes a
// client that goes silent or sends a frame 1 byte a second (it once kept its session forever).
TEST(SlowClients, SilentOrTricklingAfterHandshakeIsClosed) {
  Studio studio("slow_after_handshake", 1);
  Child server;
  server.Start(studio.ServerArgs(0, {"--sync", "time"}), studio.Log("server.log"));
  const int port = ListeningPort(server);
  ASSERT_GT(port, 0) << server.Log();
  RawClient silent(port), trickle(port);
  ASSERT_TRUE(silent.Send(protocol::Hello{"silent", 1, protocol::kProtocolVersion, ""}));
  ASSERT_TRUE(silent.Send(RawCalibration()));
  ASSERT_TRUE(trickle.Send(protocol::Hello{"trickle", 2, protocol::kProtocolVersion, ""}));
  ASSERT_TRUE(trickle.Send(RawCalibration()));
  protocol::Frame2D frame;
  frame.camera_id = 2;
  frame.points.push_back({0, 100, 100, 10});
  const auto bytes = protocol::Encode(frame);
  std::atomic<bool> stop{false};
  std::thread trickler([&] {
    for (size_t i = 0; i < bytes.size() && !stop; ++i) {
      if (!trickle.Write({bytes[i]})) break;
      for (int k = 0; k < 10 && !stop; ++k) std::this_thread::sleep_for(100ms);
    }
  });
  // Given the handshake's 5 s, 8 s is ample for any idle timeout of the same order.
  EXPECT_TRUE(silent.WaitClosed(8000ms)) << server.Log();
  EXPECT_TRUE(trickle.WaitClosed(500ms)) << server.Log();
  stop = true;
  trickler.join();
}

}  // namespace
}  // namespace mocap::reliability
