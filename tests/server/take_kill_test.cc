// A real mocap-server process, two raw-socket clients streaming over loopback, SIGKILL mid-take:
// the journal is read up to its last complete frame group, and the next server start recovers
// the take (issue 9, and issue 10's "server killed mid-take").
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "common/protocol/codec.h"
#include "server/export/take_export.h"
#include "server/take/journal_file.h"
#include "server/take/take_folder.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;
namespace asio = boost::asio;
using namespace std::chrono_literals;

const std::vector<Eigen::Vector3d> kPoints = {{0, 0, 1}, {0.3, -0.2, 1.4}, {-0.4, 0.1, 0.6}};

Camera RingCamera(int i) {
  const double a = M_PI * i;
  return testing::LookAtCamera({5 * std::cos(a), 5 * std::sin(a) + 1, 2}, {0, 0, 1});
}

struct Server {
  pid_t pid = -1;
  std::string log;
  // Starts mocap-server on a free port; returns the port, 0 when it did not come up.
  int Start(const std::string& out, const std::string& log_path,
            const std::vector<std::string>& extra) {
    log = log_path;
    pid = fork();
    if (pid == 0) {
      freopen(log_path.c_str(), "w", stderr);
      std::vector<std::string> args = {MOCAP_BIN_DIR "/mocap-server",
                                       "--port",
                                       "0",
                                       "--bind",
                                       "127.0.0.1",
                                       "--headless",
                                       "--sync",
                                       "seq",
                                       "--rate",
                                       "100",
                                       "--out",
                                       out};
      args.insert(args.end(), extra.begin(), extra.end());
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    const std::regex listening("listening on 127\\.0\\.0\\.1:([0-9]+)");
    for (int i = 0; i < 500; ++i) {
      std::ifstream in(log_path);
      const std::string text((std::istreambuf_iterator<char>(in)), {});
      std::smatch match;
      if (std::regex_search(text, match, listening)) return std::stoi(match[1]);
      std::this_thread::sleep_for(10ms);
    }
    return 0;
  }
  std::string Log() const {
    std::ifstream in(log);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  }
};

struct Client {
  asio::io_context io;
  asio::ip::tcp::socket socket{io};
  Client(int port, int id) {
    socket.connect({asio::ip::make_address("127.0.0.1"), static_cast<uint16_t>(port)});
    Send(protocol::Hello{"cam" + std::to_string(id), static_cast<uint32_t>(id),
                         protocol::kProtocolVersion, ""});
    Send(protocol::Calibration{RingCamera(id)});
  }
  void Send(const protocol::Message& m) { asio::write(socket, asio::buffer(protocol::Encode(m))); }
  void SendFrame(int id, uint64_t sequence) {
    protocol::Frame2D f;
    f.camera_id = static_cast<uint32_t>(id);
    f.sequence = sequence;
    f.capture_t_ns = static_cast<int64_t>(sequence) * 10'000'000;
    for (int m = 0; m < 3; ++m) {
      const auto px = RingCamera(id).ProjectToPixel(kPoints[m]);
      f.points.push_back({m, px->x(), px->y(), 10.f});
    }
    Send(f);
  }
};

uint64_t JournalGroups(const std::string& take_dir) {
  auto file = take::MappedFile::Open(take::JournalPath(take_dir));
  if (!file.ok()) return 0;
  return take::ScanJournal((*file)->data(), (*file)->size(), nullptr).groups;
}

TEST(TakeKill, SigkillMidTakeKeepsEveryCompleteGroupAndIsRecovered) {
  const fs::path dir = fs::temp_directory_path() / ("mocap_kill_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string out = (dir / "takes").string();
  Server server;
  const int port = server.Start(out, (dir / "server1.log").string(), {"--record", "--quiet"});
  ASSERT_GT(port, 0) << server.Log();
  {
    Client a(port, 0), b(port, 1);
    std::this_thread::sleep_for(100ms);
    for (uint64_t seq = 0; seq < 60; ++seq) {
      a.SendFrame(0, seq);
      b.SendFrame(1, seq);
      std::this_thread::sleep_for(2ms);
    }
    a.SendFrame(0, 60);  // a group the server cannot complete yet
    const auto takes = take::ListTakes(out);
    ASSERT_EQ(takes.size(), 1u) << server.Log();
    for (int i = 0; i < 300 && JournalGroups(takes[0]) < 60; ++i) std::this_thread::sleep_for(10ms);
    ASSERT_EQ(kill(server.pid, SIGKILL), 0);
    int status = 0;
    waitpid(server.pid, &status, 0);
    EXPECT_TRUE(WIFSIGNALED(status));
  }
  const std::string take_dir = take::ListTakes(out).at(0);
  EXPECT_EQ(take::ReadTakeState(take_dir), "");  // no take.json: unfinished
  auto loaded = LoadTake(take_dir, {});
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  EXPECT_FALSE(loaded->scan.finished);
  EXPECT_EQ(loaded->scan.groups, 60u) << loaded->scan.Describe();
  ASSERT_EQ(loaded->take.frame_count(), 60);
  for (int f = 0; f < 60; ++f) {
    for (int m = 0; m < 3; ++m) {
      ASSERT_TRUE(loaded->take.IsVisible(f, m)) << f;
      EXPECT_LT((loaded->take.positions[f][m] - kPoints[m] * 1000).norm(), 1e-3);
    }
  }

  // The next start recovers it (and exports it) before anything else.
  Server again;
  ASSERT_GT(again.Start(out, (dir / "server2.log").string(), {"--duration", "0.5", "--quiet"}), 0);
  int status = 0;
  waitpid(again.pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << again.Log();
  EXPECT_EQ(take::ReadTakeState(take_dir), "recovered") << again.Log();
  EXPECT_TRUE(fs::exists(fs::path(take_dir) / "take.c3d"));
  EXPECT_NE(again.Log().find("recovered take"), std::string::npos) << again.Log();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mocap
