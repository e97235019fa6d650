// mocap-export as a process: the command-line contract, bad folders, and a real export.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/formats/c3d_reader.h"
#include "common/formats/csv_reader.h"
#include "server/take_recorder.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

int Export(const std::string& args, std::string* output) {
  FILE* pipe = popen((MOCAP_BIN_DIR "/mocap-export " + args + " 2>&1").c_str(), "r");
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) *output += buffer;
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct TempDir {
  fs::path path = fs::temp_directory_path() /
                  ("mocap_export_" + std::to_string(getpid()) + "_" +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

TEST(ExportCli, HelpAndUsage) {
  std::string out;
  EXPECT_EQ(Export("--help", &out), 0);
  EXPECT_NE(out.find("--max-gap"), std::string::npos);
  out.clear();
  EXPECT_EQ(Export("x --frobnicate", &out), 2);
  out.clear();
  EXPECT_EQ(Export("", &out), 2) << out;
}

TEST(ExportCli, NotATakeFolder) {
  TempDir dir;
  std::string out;
  EXPECT_EQ(Export(dir.path.string(), &out), 1);
  EXPECT_NE(out.find("not a take folder: no journal.mcj"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(Export((dir.path / "missing").string(), &out), 1);
  EXPECT_NE(out.find("no such folder"), std::string::npos) << out;
}

TEST(ExportCli, ExportsARecordedTake) {
  TempDir dir;
  TakeRecorderOptions options;
  options.out_dir = (dir.path / "takes").string();
  options.sync_mode = SyncMode::kSequence;
  options.configured_period_ns = 10'000'000;
  options.exports = {"trc"};
  options.log = [](const std::string&) {};
  std::string take_dir;
  {
    TakeRecorder recorder(options);
    recorder.Start();
    std::vector<Camera> cams = {testing::LookAtCamera({5, 0, 2}, {0, 0, 1}),
                                testing::LookAtCamera({0, 5, 2}, {0, 0, 1})};
    for (int s = 0; s < 2; ++s) recorder.OnCamera(s, "cam" + std::to_string(s), cams[s]);
    recorder.StartTake();
    for (uint64_t seq = 0; seq < 20; ++seq) {
      Group g;
      g.key = static_cast<int64_t>(seq);
      g.sequence = seq;
      for (int s = 0; s < 2; ++s) {
        View v;
        v.camera_slot = s;
        v.frame.sequence = seq;
        if (seq != 7) {  // a one-frame gap
          const auto px = cams[s].ProjectToPixel({0.001 * seq, 0, 1});
          v.frame.points.push_back({0, px->x(), px->y(), 5.f});
        }
        g.views.push_back(v);
      }
      recorder.OnGroup(g, 10'000'000);
    }
    recorder.Shutdown();
    take_dir = recorder.finished_takes().at(0).dir;
  }
  const std::string c3d = (dir.path / "out.c3d").string(), csv = (dir.path / "out.csv").string();
  std::string out;
  ASSERT_EQ(Export(take_dir + " --c3d " + c3d + " --csv " + csv + " --max-gap 3 --units m", &out), 0)
      << out;
  EXPECT_NE(out.find("filled 1 samples"), std::string::npos) << out;
  auto read = ReadC3dFile(c3d);
  ASSERT_TRUE(read.ok()) << read.error();
  EXPECT_EQ(read->frame_count(), 20);
  EXPECT_EQ(read->units, LengthUnit::kMetre);
  EXPECT_TRUE(read->IsVisible(7, 0));  // filled
  EXPECT_NEAR(read->positions[7][0].x(), 0.007, 1e-6);
  auto table = ReadCsvFile(csv);
  ASSERT_TRUE(table.ok()) << table.error();
  EXPECT_EQ(table->frame_count(), 20);
  EXPECT_DOUBLE_EQ(table->frame_rate_hz, 100);

  // Damage the journal: the export still works and says what was dropped.
  const fs::path journal = fs::path(take_dir) / "journal.mcj";
  fs::resize_file(journal, fs::file_size(journal) - 3);
  out.clear();
  ASSERT_EQ(Export(take_dir + " --recover", &out), 0) << out;
  EXPECT_NE(out.find("dropped"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(fs::path(take_dir) / "take.bvh"));
}

}  // namespace
}  // namespace mocap
