// ServerDisplay without a window: snapshots every N groups through each view, a camera view
// waits for its camera, final snapshots at exit (fake source: no server needed).
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "server/render/server_display.h"
#include "tests/server/render_test_scene.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

struct FakeServer {
  std::shared_ptr<const Frame3D> frame;
  std::vector<NamedCamera> cameras;
  uint64_t groups = 0;

  DisplaySource Source() {
    DisplaySource source;
    source.latest_frame = [this] { return frame; };
    source.marker_set = [] {
      MarkerSet set;
      const Scene scene = testing::KnownScene();
      set.names = scene.marker_names;
      set.bones = scene.bones;
      return std::optional<MarkerSet>(set);
    };
    source.cameras = [this] { return cameras; };
    source.groups_processed = [this] { return groups; };
    source.recording_state = [] { return std::string("REC"); };
    return source;
  }
  void NextFrame(uint64_t sequence) {
    auto f = std::make_shared<Frame3D>();
    f->sequence = sequence;
    for (const auto& m : testing::KnownScene().markers) {
      Marker3D marker;
      marker.position_m = m->position_m;
      f->markers.push_back(marker);
    }
    frame = f;
    ++groups;
  }
};

std::vector<std::string> Files(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(ServerDisplay, SnapshotsEveryNGroupsThroughEachViewAndAtExit) {
  const fs::path dir = fs::path(::testing::TempDir()) / "render_display_test";
  fs::remove_all(dir);
  FakeServer server;
  DisplayOptions options;
  options.snapshot_every = 3;
  options.snapshot_dir = dir.string();
  options.snapshot_views = {"free", "cam0"};
  options.snapshot_size = cv::Size(320, 240);
  std::vector<std::string> log;
  options.log = [&](const std::string& line) { log.push_back(line); };
  auto display = ServerDisplay::Create(options, server.Source(), DisplayHooks{});
  ASSERT_TRUE(display.ok()) << display.error();

  for (uint64_t seq = 1; seq <= 3; ++seq) {  // group 3: a snapshot, cam0 not connected yet
    server.NextFrame(seq);
    ASSERT_TRUE((*display)->Tick());
  }
  server.cameras = {{"cam0", testing::DistortedCamera()}};
  for (uint64_t seq = 4; seq <= 7; ++seq) {  // group 6: both views
    server.NextFrame(seq);
    ASSERT_TRUE((*display)->Tick());
  }
  ASSERT_TRUE((*display)->Finish().ok());
  EXPECT_EQ(Files(dir),
            (std::vector<std::string>{"cam0_000006.png", "final_cam0.png", "final_free.png",
                                      "free_000003.png", "free_000006.png"}));
  EXPECT_EQ((*display)->snapshots_written(), 5);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("cam0"), std::string::npos);
  const cv::Mat image = cv::imread((dir / "final_cam0.png").string());
  EXPECT_EQ(image.size(), cv::Size(320, 240));
  fs::remove_all(dir);
}

TEST(ServerDisplay, FinishWithoutAnyFrameSaysSo) {
  const fs::path dir = fs::path(::testing::TempDir()) / "render_display_empty";
  FakeServer server;
  DisplayOptions options;
  options.snapshot_dir = dir.string();
  auto display = ServerDisplay::Create(options, server.Source(), DisplayHooks{});
  ASSERT_TRUE(display.ok());
  EXPECT_TRUE((*display)->Tick());
  Status finished = (*display)->Finish();
  ASSERT_FALSE(finished.ok());
  EXPECT_NE(finished.error().find("no 3D frame"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mocap
