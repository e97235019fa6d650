// mocap-bench-load: the load generator of scripts/load. N camera clients speak the real wire
// protocol (common/protocol) over TCP to one mocap-server: Hello, Calibration, (client 0) a
// MarkerSet, then a Frame2D per camera every 1/rate s with M labelled points, then EndOfStream.
//
// The scene is consistent with a real rig, so the server labels and triangulates it: N cameras
// on a ring of radius 4 m (heights 1.5 m and 2.5 m alternating, 640x480, fx 500 px) look at
// (0, 0, 1) m; M markers sit at fixed pseudo-random places in a 1.6 x 1.6 x 1.4 m box (seed 1,
// at least 12 cm apart) and the whole set sways 0.2 m along X at 0.5 Hz. Each point is the exact
// projection (px, distorted model) of its marker at the frame's time, area 10 px, labelled with
// its index in the marker set; points behind a camera or outside its image are left out.
//
// Threading: one sender thread stamps and writes every client's frame of a tick (as cameras
// triggered together), so the generator costs the server as little CPU as possible; replies
// (MarkerSet, Status) are drained without blocking. capture_t_ns is this machine's steady clock
// (the server's clock too on loopback, so no TimeSync is needed: the server's offset stays 0).
// Output: one JSON object on stdout (frames sent, ticks late, send lag); progress on stderr.
// Failure: exits 1 with a message naming the server address and what failed (connect, write).
#include <boost/asio.hpp>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "common/protocol/codec.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

namespace asio = boost::asio;
using Clock = std::chrono::steady_clock;

struct LoadOptions {
  std::string host = "127.0.0.1";
  int port = 7878;
  int clients = 16;
  double rate_hz = 240;
  int markers = 50;
  double seconds = 60;
};

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

Camera RingCamera(int i, int n) {
  const double a = 2 * M_PI * i / n;
  const double height_m = (i % 2 == 0) ? 1.5 : 2.5;
  return testing::LookAtCamera({4 * std::cos(a), 4 * std::sin(a), height_m}, {0, 0, 1});
}

// M marker positions in the box, at least 12 cm apart (fewer tries than markers never happens
// for M <= 200 in this box).
std::vector<Eigen::Vector3d> MarkerLayout(int count) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> xy(-0.8, 0.8), z(0.3, 1.7);
  std::vector<Eigen::Vector3d> points;
  for (int tries = 0; static_cast<int>(points.size()) < count && tries < 100000; ++tries) {
    const Eigen::Vector3d p(xy(rng), xy(rng), z(rng));
    bool far = true;
    for (const auto& q : points) far = far && (p - q).norm() >= 0.12;
    if (far) points.push_back(p);
  }
  return points;
}

MarkerSet Names(int count) {
  MarkerSet set;
  for (int i = 0; i < count; ++i) set.names.push_back("L" + std::to_string(i));
  return set;
}

protocol::Frame2D ProjectFrame(const Camera& camera, uint32_t id, uint64_t sequence,
                               const std::vector<Eigen::Vector3d>& points, double t_s) {
  protocol::Frame2D frame;
  frame.camera_id = id;
  frame.sequence = sequence;
  const Eigen::Vector3d sway(0.2 * std::sin(2 * M_PI * 0.5 * t_s), 0, 0);
  for (size_t m = 0; m < points.size(); ++m) {
    const auto px = camera.ProjectToPixel(points[m] + sway);
    if (!px || px->x() < 0 || px->y() < 0 || px->x() > camera.image_width - 1 ||
        px->y() > camera.image_height - 1) {
      continue;
    }
    frame.points.push_back({static_cast<int32_t>(m), px->x(), px->y(), 10.f});
  }
  return frame;
}

class LoadClient {
 public:
  LoadClient(asio::io_context& io, int id, int count)
      : socket_(io), id_(id), camera_(RingCamera(id, count)) {}
  bool Connect(const LoadOptions& o, const MarkerSet* offer, std::string* error) {
    boost::system::error_code ec;
    socket_.connect({asio::ip::make_address(o.host, ec), static_cast<uint16_t>(o.port)}, ec);
    if (ec) {
      *error = "connect to " + o.host + ":" + std::to_string(o.port) + ": " + ec.message();
      return false;
    }
    socket_.set_option(asio::ip::tcp::no_delay(true));
    const std::string name = "load" + std::to_string(id_);
    return Send(protocol::Hello{name, static_cast<uint32_t>(id_), protocol::kProtocolVersion, ""},
                error) &&
           Send(protocol::Calibration{camera_}, error) &&
           (offer == nullptr || Send(protocol::MarkerSetMessage{*offer}, error));
  }
  bool Send(const protocol::Message& message, std::string* error) {
    bytes_.clear();
    if (!protocol::EncodeTo(message, &bytes_, error)) return false;
    boost::system::error_code ec;
    asio::write(socket_, asio::buffer(bytes_), ec);
    if (ec) *error = "client load" + std::to_string(id_) + ": write: " + ec.message();
    return !ec;
  }
  // Reads whatever the server sent, without blocking.
  void Drain() {
    boost::system::error_code ec;
    size_t available = socket_.available(ec);
    while (!ec && available > 0) {
      scratch_.resize(available);
      socket_.read_some(asio::buffer(scratch_), ec);
      available = socket_.available(ec);
    }
  }
  const Camera& camera() const { return camera_; }
  int id() const { return id_; }

 private:
  asio::ip::tcp::socket socket_;
  int id_;
  Camera camera_;
  std::vector<uint8_t> bytes_, scratch_;
};

int Run(const LoadOptions& o) {
  asio::io_context io;
  const auto points = MarkerLayout(o.markers);
  const MarkerSet set = Names(static_cast<int>(points.size()));
  std::vector<std::unique_ptr<LoadClient>> clients;
  std::string error;
  for (int i = 0; i < o.clients; ++i) {
    clients.push_back(std::make_unique<LoadClient>(io, i, o.clients));
    if (!clients.back()->Connect(o, i == 0 ? &set : nullptr, &error)) {
      std::cerr << "mocap-bench-load: " << error << std::endl;
      return 1;
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // marker set in, sessions up
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o.rate_hz));
  const uint64_t ticks = static_cast<uint64_t>(std::llround(o.seconds * o.rate_hz));
  uint64_t frames_sent = 0, ticks_late = 0, points_sent = 0;
  int64_t max_lag_ns = 0;
  const Clock::time_point start = Clock::now();
  for (uint64_t k = 0; k < ticks; ++k) {
    const Clock::time_point due = start + period * k;
    std::this_thread::sleep_until(due);
    const int64_t lag_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - due).count();
    max_lag_ns = std::max(max_lag_ns, lag_ns);
    if (lag_ns > std::chrono::duration_cast<std::chrono::nanoseconds>(period).count()) ++ticks_late;
    const double t_s = static_cast<double>(k) / o.rate_hz;
    for (auto& client : clients) {
      protocol::Frame2D frame =
          ProjectFrame(client->camera(), static_cast<uint32_t>(client->id()), k, points, t_s);
      frame.capture_t_ns = NowNs();
      points_sent += frame.points.size();
      if (!client->Send(frame, &error)) {
        std::cerr << "mocap-bench-load: " << error << " (frame " << k << ")" << std::endl;
        return 1;
      }
      ++frames_sent;
      client->Drain();
    }
    if (k > 0 && k % std::max<uint64_t>(1, static_cast<uint64_t>(o.rate_hz * 10)) == 0) {
      std::cerr << "mocap-bench-load: " << k << " of " << ticks << " ticks" << std::endl;
    }
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  for (auto& client : clients) {
    if (!client->Send(protocol::EndOfStream{ticks}, &error)) {
      std::cerr << "mocap-bench-load: " << error << std::endl;
    }
  }
  nlohmann::json j;
  j["clients"] = o.clients;
  j["rate_hz"] = o.rate_hz;
  j["markers"] = static_cast<int>(points.size());
  j["points_per_frame_mean"] = frames_sent ? static_cast<double>(points_sent) / frames_sent : 0.0;
  j["ticks"] = ticks;
  j["frames_sent"] = frames_sent;
  j["ticks_late"] = ticks_late;  // ticks that started more than one period behind schedule
  j["send_lag_max_ms"] = max_lag_ns * 1e-6;
  j["wall_s"] = wall_s;
  std::cout << j.dump(2) << std::endl;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the EndOfStreams land
  return 0;
}

}  // namespace
}  // namespace mocap

int main(int argc, char** argv) {
  mocap::LoadOptions o;
  std::string server = "127.0.0.1:7878";
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "-h" || flag == "--help") {
      std::cout << "Usage: mocap-bench-load [--server HOST:PORT] [--clients N] [--rate HZ]\n"
                   "                        [--markers M] [--seconds S]\n"
                   "Streams N synthetic cameras' Frame2Ds to mocap-server (see scripts/load);\n"
                   "prints a JSON summary on stdout.\n";
      return 0;
    }
    if (i + 1 >= argc) {
      std::cerr << "mocap-bench-load: " << flag << " needs a value (try --help)" << std::endl;
      return 2;
    }
    const std::string value = argv[++i];
    try {
      if (flag == "--server") {
        server = value;
      } else if (flag == "--clients") {
        o.clients = std::stoi(value);
      } else if (flag == "--rate") {
        o.rate_hz = std::stod(value);
      } else if (flag == "--markers") {
        o.markers = std::stoi(value);
      } else if (flag == "--seconds") {
        o.seconds = std::stod(value);
      } else {
        std::cerr << "mocap-bench-load: unknown flag '" << flag << "' (try --help)" << std::endl;
        return 2;
      }
    } catch (const std::exception&) {
      std::cerr << "mocap-bench-load: " << flag << ": '" << value << "' is not a number"
                << std::endl;
      return 2;
    }
  }
  const size_t colon = server.rfind(':');
  if (colon == std::string::npos) {
    std::cerr << "mocap-bench-load: --server '" << server << "' is not HOST:PORT" << std::endl;
    return 2;
  }
  o.host = server.substr(0, colon);
  o.port = std::atoi(server.c_str() + colon + 1);
  if (o.clients < 1 || o.clients > 64 || o.rate_hz <= 0 || o.markers < 1 || o.markers > 1024 ||
      o.seconds <= 0) {
    std::cerr << "mocap-bench-load: need 1..64 clients, a positive rate and duration, 1..1024 "
                 "markers"
              << std::endl;
    return 2;
  }
  return mocap::Run(o);
}
