// Network trouble between one camera and the server (issue 10), with a delaying TCP proxy in
// place of `tc netem` (tests/testing/delay_proxy.h; the kernel here has no netem): delay,
// jitter and held segments (what a lost one costs over TCP). In-process server and ServerLink
// clients over real loopback TCP, `--sync time` at 100 Hz.
//
// The markers move 10 mm per frame, so a view put into the group of another instant would be
// 1 px off in its camera: every marker of every group with that camera's view must use all
// three views with no reprojection error. The held frames come more than the group timeout
// late: they must be counted late, never grouped.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <mutex>
#include <thread>

#include "client/net/server_link.h"
#include "server/mocap_server.h"
#include "tests/testing/delay_proxy.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

using namespace std::chrono_literals;
constexpr int kCameras = 3, kFrames = 300;
constexpr int64_t kPeriodNs = 10'000'000;  // 100 Hz
constexpr double kSpeedMPerS = 1.0;        // 10 mm per frame

// Five markers on a circle of 0.3 m around the volume's centre, at 1 m/s.
Eigen::Vector3d MarkerAt(int m, int64_t t_ns, int64_t t0_ns) {
  constexpr double kRadiusM = 0.3;
  const double angle = kSpeedMPerS / kRadiusM * static_cast<double>(t_ns - t0_ns) * 1e-9 + 1.2 * m;
  return {kRadiusM * std::cos(angle), kRadiusM * std::sin(angle), 0.8 + 0.1 * m};
}

Camera CameraOf(int i) {
  const double a = 2 * M_PI * i / kCameras;
  return testing::LookAtCamera({5 * std::cos(a), 5 * std::sin(a), 2}, {0, 0, 1});
}

struct Frames {
  std::mutex mu;
  std::vector<Frame3D> frames;
};

TEST(NetworkTrouble, DelayedJitteredCameraStaysInItsGroupsAndLateFramesAreCounted) {
  ServerOptions options;
  options.bind_address = "127.0.0.1";
  options.port = 0;
  options.quiet = true;
  options.sync.mode = SyncMode::kTime;
  options.sync.frame_period_ns = kPeriodNs;
  options.sync.group_timeout_ns = 50'000'000;
  options.sync.expect_cameras = kCameras;
  MarkerSet markers;
  for (int m = 0; m < 5; ++m) markers.names.push_back("M" + std::to_string(m));
  options.marker_set = markers;
  Frames got;
  MocapServer server(options);
  server.SetFrameCallback([&](const Frame3D& f) {
    std::lock_guard<std::mutex> lock(got.mu);
    got.frames.push_back(f);
  });
  ASSERT_TRUE(server.Start().ok());
  // cam2: 4 ms +- 3 ms each way, and every 40th chunk from it held 120 ms (> the 50 ms timeout).
  testing::DelayProxy proxy(server.port(), {4000us, 3000us, 40, 120000us, 7});

  std::vector<Camera> cameras;
  std::vector<std::unique_ptr<ServerLink>> links;
  for (int i = 0; i < kCameras; ++i) {
    cameras.push_back(CameraOf(i));
    ServerLinkOptions o;
    o.port = i == 2 ? proxy.port() : server.port();
    o.client_name = "cam" + std::to_string(i);
    o.camera_id = static_cast<uint32_t>(i);
    o.calibration = cameras.back();
    links.push_back(std::make_unique<ServerLink>(o));
    links.back()->Start();
  }
  std::this_thread::sleep_for(600ms);  // connected, and the start-up burst of TimeSyncs done
  for (const auto& link : links) ASSERT_EQ(link->Stats().state, LinkState::kConnected);

  // Capture times are the schedule's, as a camera stamps its exposures: a late wake-up of this
  // thread on a loaded machine must not put two frames of one camera into one period.
  auto next = std::chrono::steady_clock::now();
  const int64_t t0_ns = next.time_since_epoch().count();
  for (int k = 0; k < kFrames; ++k) {
    next += std::chrono::nanoseconds(kPeriodNs);
    std::this_thread::sleep_until(next);
    const int64_t t_ns = next.time_since_epoch().count();
    for (int i = 0; i < kCameras; ++i) {
      protocol::Frame2D f;
      f.camera_id = static_cast<uint32_t>(i);
      f.sequence = static_cast<uint64_t>(k);
      f.capture_t_ns = t_ns;
      for (int m = 0; m < 5; ++m) {
        const auto px = cameras[i].ProjectToPixel(MarkerAt(m, t_ns, t0_ns));
        ASSERT_TRUE(px && cameras[i].InImage(*px));
        f.points.push_back({m, px->x(), px->y(), 10.f});
      }
      links[i]->SendFrame(std::move(f));
    }
  }
  for (auto& link : links) EXPECT_TRUE(link->FinishStream(kFrames, 3s));
  const double cam2_offset_ms = links[2]->Stats().clock_offset_ms;
  const double cam2_round_trip_ms = links[2]->Stats().round_trip_ms;
  links.clear();
  server.Stop();

  const auto stats = server.stats().ToJson();
  std::lock_guard<std::mutex> lock(got.mu);
  int with_cam2 = 0, without_cam2 = 0;
  for (const Frame3D& f : got.frames) {
    if (f.views < kCameras) {
      ++without_cam2;
      continue;
    }
    ++with_cam2;
    for (size_t m = 0; m < f.markers.size(); ++m) {
      const Marker3D& marker = f.markers[m];
      ASSERT_TRUE(marker.position_m) << "group " << f.sequence << " marker " << m;
      EXPECT_EQ(marker.camera_slots.size(), 3u) << "group " << f.sequence << " marker " << m;
      EXPECT_LT(marker.rms_reprojection_px, 0.01) << "group " << f.sequence << " marker " << m;
    }
  }
  std::cout << "groups with cam2 " << with_cam2 << ", without " << without_cam2 << "; chunks held "
            << proxy.holds() << "; frames late " << stats["frames_late"] << "; cam2 clock offset "
            << cam2_offset_ms << " ms (true 0), best round trip " << cam2_round_trip_ms << " ms\n";
  EXPECT_GE(static_cast<int>(got.frames.size()), kFrames);
  // A held chunk makes cam2 miss at most the groups of the hold (120 ms: 12 periods) behind it.
  ASSERT_GT(proxy.holds(), 2);
  EXPECT_GE(with_cam2, kFrames - proxy.holds() * 13);
  EXPECT_GT(stats["frames_late"].get<int>(), 0) << stats.dump();
  EXPECT_EQ(stats["frames_dropped"].get<int>(), 0) << stats.dump();
  // The skew the server applies to cam2: the fastest TimeSync round trip wins, so the error is at
  // most half that round trip's asymmetry (within the 3 ms jitter, plus the scheduling delays of
  // a loaded machine); a view is grouped with its instant while the skew stays under half a
  // period (5 ms). Measured 0.07-0.74 ms, 1.36 under ThreadSanitizer, up to 1.5 with three busy
  // loops on the two cores.
  EXPECT_LT(std::abs(cam2_offset_ms), 4.0);
}

}  // namespace
}  // namespace mocap
