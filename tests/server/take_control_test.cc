// A client's Control message starts and stops a take on an in-process server (loopback TCP).
#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio.hpp>
#include <filesystem>
#include <thread>

#include "common/protocol/codec.h"
#include "server/mocap_server.h"
#include "server/take/take_folder.h"
#include "server/take_recorder.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;
namespace asio = boost::asio;
using namespace std::chrono_literals;

struct Client {
  asio::io_context io;
  asio::ip::tcp::socket socket{io};
  std::vector<uint8_t> rx;
  Client(uint16_t port, int id, const Camera& camera) {
    socket.connect({asio::ip::make_address("127.0.0.1"), port});
    Send(protocol::Hello{"cam" + std::to_string(id), static_cast<uint32_t>(id),
                         protocol::kProtocolVersion, ""});
    Send(protocol::Calibration{camera});
  }
  void Send(const protocol::Message& m) { asio::write(socket, asio::buffer(protocol::Encode(m))); }
  // Reads until a Status of kind kInfo arrives; returns its text.
  std::string ReadInfo() {
    std::array<uint8_t, 4096> buffer;
    while (true) {
      size_t used = 0;
      while (true) {
        auto r = protocol::Decode(rx.data() + used, rx.size() - used);
        if (r.status != protocol::DecodeStatus::kComplete) break;
        used += r.bytes_consumed;
        auto* s = std::get_if<protocol::StatusMessage>(&r.message);
        if (s && s->code == protocol::StatusCode::kInfo) {
          rx.erase(rx.begin(), rx.begin() + used);
          return s->text;
        }
      }
      rx.erase(rx.begin(), rx.begin() + used);
      boost::system::error_code ec;
      const size_t n = socket.read_some(asio::buffer(buffer), ec);
      if (ec) return "";
      rx.insert(rx.end(), buffer.begin(), buffer.begin() + n);
    }
  }
};

TEST(TakeControl, ControlMessagesStartAndStopATake) {
  const fs::path dir = fs::temp_directory_path() / ("mocap_control_" + std::to_string(getpid()));
  fs::remove_all(dir);
  TakeRecorderOptions take_options;
  take_options.out_dir = dir.string();
  take_options.sync_mode = SyncMode::kSequence;
  take_options.configured_period_ns = 10'000'000;
  take_options.log = [](const std::string&) {};
  TakeRecorder recorder(take_options);
  recorder.Start();
  ServerOptions options;
  options.bind_address = "127.0.0.1";
  options.port = 0;
  options.quiet = true;
  options.sync.mode = SyncMode::kSequence;
  options.recorder = &recorder;
  std::atomic<int> groups{
      0};  // before the server: its pipeline thread counts into it until destroyed
  MocapServer server(options);
  server.SetFrameCallback([&groups](const Frame3D&) { ++groups; });
  ASSERT_TRUE(server.Start().ok());
  auto wait_groups = [&groups](int n) {
    for (int i = 0; i < 500 && groups < n; ++i) std::this_thread::sleep_for(10ms);
    return groups.load();
  };

  const std::vector<Camera> cams = {testing::LookAtCamera({5, 0, 2}, {0, 0, 1}),
                                    testing::LookAtCamera({0, 5, 2}, {0, 0, 1})};
  Client a(server.port(), 0, cams[0]), b(server.port(), 1, cams[1]);
  auto send_frames = [&](uint64_t from, uint64_t to) {
    for (uint64_t seq = from; seq < to; ++seq) {
      for (int c = 0; c < 2; ++c) {
        protocol::Frame2D f;
        f.camera_id = static_cast<uint32_t>(c);
        f.sequence = seq;
        const auto px = cams[c].ProjectToPixel({0, 0, 1});
        f.points.push_back({0, px->x(), px->y(), 5.f});
        (c == 0 ? a : b).Send(f);
      }
    }
  };
  send_frames(0, 5);  // before the take: not recorded
  ASSERT_EQ(wait_groups(5), 5);
  a.Send(protocol::Control{protocol::ControlCommand::kStartRecording});
  EXPECT_NE(a.ReadInfo().find("recording started by client 'cam0'"), std::string::npos);
  send_frames(5, 25);
  ASSERT_EQ(wait_groups(25), 25);
  b.Send(protocol::Control{protocol::ControlCommand::kStopRecording});
  EXPECT_NE(b.ReadInfo().find("recording stopped by client 'cam1'"), std::string::npos);
  b.Send(protocol::Control{protocol::ControlCommand::kStopRecording});
  EXPECT_EQ(b.ReadInfo(), "not recording");
  recorder.WaitIdle();
  const auto takes = recorder.finished_takes();
  ASSERT_EQ(takes.size(), 1u);
  EXPECT_EQ(takes[0].groups, 20u);
  EXPECT_EQ(takes[0].frames, 20);
  EXPECT_EQ(take::ReadTakeState(takes[0].dir), "finished");
  server.Stop();
  recorder.Shutdown();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mocap
