// Fault-test harness: real mocap-server / mocap-client processes (from MOCAP_BIN_DIR, the same
// build), a static synthetic take and a 3-camera rig written to a temporary folder, raw loopback
// sockets, and readers for the server's log, --stats JSON and take journal.
//
// The take is static (8 markers, 40 mm, at least 0.45 m apart, 100 Hz, in mm): a client
// restarted mid-take renders the same scene as the others from its first frame, so with
// `--sync time` its views are consistent with the running cameras' (a moving take would put a
// restarted camera at frame 0 while the others are at frame N).
// Units: steady-clock ns (std::chrono::steady_clock = CLOCK_MONOTONIC, the server's clock too on
// one machine), metres for the rig. Threading: test thread only.
// Failure: helpers return false / empty and the tests assert with the server's log attached.
#pragma once

#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "common/camera/camera_io.h"
#include "common/formats/trc_writer.h"
#include "common/protocol/codec.h"
#include "server/take/journal_file.h"
#include "server/take/journal_format.h"
#include "server/take/take_folder.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap::reliability {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

inline int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// A port that was free a moment ago (bound to 0 and released).
inline int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

// A child process whose stderr and stdout go to `log`.
class Child {
 public:
  Child() = default;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  void Start(std::vector<std::string> args, const std::string& log) {
    log_ = log;
    start_ns_ = SteadyNs();
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    exited_ = false;
  }
  void Signal(int sig) const { kill(pid_, sig); }
  // The exit status (waitpid's) once it ended within `timeout`; nullopt while it still runs.
  std::optional<int> Wait(std::chrono::milliseconds timeout) {
    if (exited_) return status_;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    do {
      if (waitpid(pid_, &status_, WNOHANG) == pid_) {
        exited_ = true;
        return status_;
      }
      std::this_thread::sleep_for(5ms);
    } while (std::chrono::steady_clock::now() < deadline);
    return std::nullopt;
  }
  bool ExitedOk() {
    const auto s = Wait(0ms);
    return s && WIFEXITED(*s) && WEXITSTATUS(*s) == 0;
  }
  std::string Log() const { return ReadText(log_); }
  int64_t start_ns() const { return start_ns_; }

 private:
  pid_t pid_ = -1;
  bool exited_ = true;
  int status_ = 0;
  std::string log_;
  int64_t start_ns_ = 0;
};

// The frames a mocap-client's log says it sent ("mocap-client NAME: N frames sent, ..."), or
// nullopt when it does not say.
inline std::optional<uint64_t> FramesSent(const std::string& log, const std::string& name) {
  const std::string prefix = "mocap-client " + name + ": ";
  for (size_t at = log.find(prefix); at != std::string::npos; at = log.find(prefix, at + 1)) {
    const size_t number = at + prefix.size();
    const size_t end = log.find(" frames sent", number);
    if (end == std::string::npos || log.find('\n', number) < end) continue;
    const std::string digits = log.substr(number, end - number);
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    return std::stoull(digits);
  }
  return std::nullopt;
}

// True when a line of `log` holds `first` and, after it, `then` (std::regex is avoided: GCC 12
// reports a false -Wmaybe-uninitialized in it under -fsanitize=address -O2).
inline bool HasLine(const std::string& log, const std::string& first, const std::string& then) {
  size_t line_start = 0;
  while (line_start < log.size()) {
    size_t line_end = log.find('\n', line_start);
    if (line_end == std::string::npos) line_end = log.size();
    const std::string line = log.substr(line_start, line_end - line_start);
    const size_t at = line.find(first);
    if (at != std::string::npos && line.find(then, at + first.size()) != std::string::npos) {
      return true;
    }
    line_start = line_end + 1;
  }
  return false;
}

// Counts the lines of `log` that hold `first` and, after it, `then`.
inline int CountLines(const std::string& log, const std::string& first, const std::string& then) {
  int n = 0;
  size_t line_start = 0;
  while (line_start < log.size()) {
    size_t line_end = log.find('\n', line_start);
    if (line_end == std::string::npos) line_end = log.size();
    n += HasLine(log.substr(line_start, line_end - line_start), first, then);
    line_start = line_end + 1;
  }
  return n;
}

// Waits until a line of `child`'s log holds `first` and, after it, `then`.
inline bool WaitForLog(const Child& child, const std::string& first, const std::string& then,
                       std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  do {
    if (HasLine(child.Log(), first, then)) return true;
    std::this_thread::sleep_for(10ms);
  } while (std::chrono::steady_clock::now() < deadline);
  return false;
}

// The temporary studio: a folder with the static take and the rig.
struct Studio {
  fs::path dir;
  std::string take;                // static.trc
  std::vector<std::string> calib;  // cam0.yaml ...
  static constexpr int kFrames = 600;
  static constexpr double kRateHz = 100;

  explicit Studio(const std::string& name, int cameras = 3) {
    dir = fs::temp_directory_path() / ("mocap_rel_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "logs");
    MarkerTake t;
    const std::vector<Eigen::Vector3d> markers_mm = {
        {0, 0, 1000},    {450, 0, 1400},  {-450, 100, 600},   {0, 500, 1700},
        {0, -500, 1200}, {400, 450, 500}, {-400, -450, 1500}, {-300, 450, 1100}};
    for (size_t m = 0; m < markers_mm.size(); ++m)
      t.marker_names.push_back("M" + std::to_string(m));
    t.frame_rate_hz = kRateHz;
    t.units = LengthUnit::kMillimetre;
    t.positions.assign(kFrames, markers_mm);
    take = (dir / "static.trc").string();
    WriteTrcFile(take, t);
    for (int i = 0; i < cameras; ++i) {
      const double a = 2 * M_PI * i / cameras;
      const Camera cam = testing::LookAtCamera({3 * std::cos(a), 3 * std::sin(a), 2}, {0, 0, 1.1});
      calib.push_back((dir / ("cam" + std::to_string(i) + ".yaml")).string());
      WriteCameraFile(calib.back(), cam);
    }
  }
  ~Studio() { fs::remove_all(dir); }
  std::string Log(const std::string& name) const { return (dir / "logs" / name).string(); }

  // mocap-server on 127.0.0.1:port (time sync at 100 Hz unless `extra` says otherwise).
  std::vector<std::string> ServerArgs(int port, std::vector<std::string> extra) const {
    std::vector<std::string> args = {MOCAP_BIN_DIR "/mocap-server",
                                     "--port",
                                     std::to_string(port),
                                     "--bind",
                                     "127.0.0.1",
                                     "--headless",
                                     "--rate",
                                     "100"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  // mocap-client `cam<i>` paced at 100 fps; `frames` 0: the whole take (6 s).
  std::vector<std::string> ClientArgs(int port, int i, int frames = 0) const {
    std::string source = "synth:" + take + "?marker_mm=40&seed=" + std::to_string(i + 1);
    if (frames > 0) source += "&frames=" + std::to_string(frames);
    return {MOCAP_BIN_DIR "/mocap-client",
            "--server",
            "127.0.0.1:" + std::to_string(port),
            "--camera-id",
            std::to_string(i),
            "--calib",
            calib[i],
            "--source",
            source,
            "--fps",
            "100"};
  }
};

// The port a mocap-server printed ("listening on 127.0.0.1:P"), 0 when it did not.
inline int ListeningPort(const Child& server) {
  const std::string prefix = "listening on 127.0.0.1:";
  if (!WaitForLog(server, prefix, "", 5000ms)) return 0;
  const std::string log = server.Log();
  return std::atoi(log.c_str() + log.find(prefix) + prefix.size());
}

// What a take journal says, per camera name.
struct JournalSummary {
  struct CameraViews {
    uint64_t views = 0;
    std::vector<int64_t> arrival_ns;  // every view's arrival (server clock), in journal order
    // Per view: how many views its group had (>= 2: the group was triangulated with it).
    std::vector<uint32_t> group_views;
    std::vector<int> labelled_points;
  };
  uint64_t groups = 0;
  bool finished = false;
  std::map<std::string, CameraViews> cameras;
};

inline std::optional<JournalSummary> SummarizeJournal(const std::string& take_dir) {
  class Visitor : public take::JournalVisitor {
   public:
    explicit Visitor(JournalSummary* s) : s_(s) {}
    void OnCamera(const take::JournalCamera& c) override { names_[c.slot] = c.name; }
    void OnGroup(const Group& g, const take::GroupEnd&) override {
      ++s_->groups;
      for (const View& v : g.views) {
        auto& cam = s_->cameras[names_[v.camera_slot]];
        ++cam.views;
        cam.arrival_ns.push_back(v.arrival_t_ns);
        cam.group_views.push_back(static_cast<uint32_t>(g.views.size()));
        int labelled = 0;
        for (const auto& p : v.frame.points) labelled += p.marker_index >= 0;
        cam.labelled_points.push_back(labelled);
      }
    }

   private:
    JournalSummary* s_;
    std::map<int, std::string> names_;
  };
  auto file = take::MappedFile::Open(take::JournalPath(take_dir));
  if (!file.ok()) return std::nullopt;
  JournalSummary summary;
  Visitor visitor(&summary);
  summary.finished = take::ScanJournal((*file)->data(), (*file)->size(), &visitor).finished;
  return summary;
}

inline nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

// A raw loopback TCP client (blocking; writes use MSG_NOSIGNAL).
class RawClient {
 public:
  // `receive_buffer_bytes` > 0 shrinks SO_RCVBUF before connecting (a client that stops reading
  // then fills the server's send buffer quickly).
  explicit RawClient(int port, int receive_buffer_bytes = 0) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer_bytes > 0) {
      setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    }
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~RawClient() { close(fd_); }
  bool connected() const { return connected_; }
  bool Write(const std::vector<uint8_t>& bytes) {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return false;
      done += static_cast<size_t>(n);
    }
    return true;
  }
  bool Send(const protocol::Message& m) { return Write(protocol::Encode(m)); }
  // True once the server closed the connection (EOF or reset), reading and discarding whatever
  // it sent first; false when it is still open after `timeout`.
  bool WaitClosed(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    char buffer[4096];
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) return true;
    }
    return false;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

}  // namespace mocap::reliability
