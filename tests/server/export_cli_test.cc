// mocap-export as a process: the command-line contract, bad folders, and a real export.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/formats/c3d_reader.h"
#include "common/formats/csv_reader.h"
#include "common/formats/motion_analysis.h"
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
  fs::path path =
      fs::temp_directory_path() / ("mocap_export_" + std::to_string(getpid()) + "_" +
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
  ASSERT_EQ(Export(take_dir + " --c3d " + c3d + " --csv " + csv + " --max-gap 3 --units m", &out),
            0)
      << out;
  EXPECT_NE(out.find("filled 1 samples"), std::string::npos) << out;
  EXPECT_NE(out.find("the backward pass measured 0 samples"), std::string::npos) << out;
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

  out.clear();
  ASSERT_EQ(Export(take_dir + " --trc " + (dir.path / "f.trc").string() + " --forward-only", &out),
            0)
      << out;
  EXPECT_EQ(out.find("backward pass"), std::string::npos) << out;

  // Damage the journal: the export still works and says what was dropped.
  const fs::path journal = fs::path(take_dir) / "journal.mcj";
  fs::resize_file(journal, fs::file_size(journal) - 3);
  out.clear();
  ASSERT_EQ(Export(take_dir + " --recover", &out), 0) << out;
  EXPECT_NE(out.find("dropped"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(fs::path(take_dir) / "take.bvh"));
}

std::vector<std::string> ReadLines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// A recorded take of three markers A, B, C with bones A-B and B-C meeting at a right angle at
// B, seen by two cameras; B moves along x. The recorder's automatic export (trc only) adds the
// motion analysis.
std::string RecordRightAngleTake(const fs::path& out_dir) {
  TakeRecorderOptions options;
  options.out_dir = out_dir.string();
  options.sync_mode = SyncMode::kSequence;
  options.configured_period_ns = 10'000'000;
  options.exports = {"trc"};
  options.log = [](const std::string&) {};
  TakeRecorder recorder(options);
  recorder.Start();
  std::vector<Camera> cams = {testing::LookAtCamera({5, 0, 2}, {0, 0, 1}),
                              testing::LookAtCamera({0, 5, 2}, {0, 0, 1})};
  for (int s = 0; s < 2; ++s) recorder.OnCamera(s, "cam" + std::to_string(s), cams[s]);
  MarkerSet set;
  set.names = {"A", "B", "C"};
  set.bones = {{0, 1}, {1, 2}};
  recorder.OnMarkerSet(set);
  recorder.StartTake();
  for (uint64_t seq = 0; seq < 30; ++seq) {
    Group g;
    g.key = static_cast<int64_t>(seq);
    g.sequence = seq;
    const Eigen::Vector3d b(0.002 * seq, 0, 1);
    const std::vector<Eigen::Vector3d> points = {b + Eigen::Vector3d(0.3, 0, 0), b,
                                                 b + Eigen::Vector3d(0, 0, 0.4)};
    for (int s = 0; s < 2; ++s) {
      View v;
      v.camera_slot = s;
      v.frame.sequence = seq;
      for (int m = 0; m < 3; ++m) {
        if (seq == 12 && m == 2) continue;  // C missing in one frame
        const auto px = cams[s].ProjectToPixel(points[m]);
        v.frame.points.push_back({m, px->x(), px->y(), 5.f});
      }
      g.views.push_back(v);
    }
    recorder.OnGroup(g, 10'000'000);
  }
  recorder.Shutdown();
  return recorder.finished_takes().at(0).dir;
}

TEST(ExportCli, MotionAnalysisRotationalBvhAndOneEuro) {
  TempDir dir;
  const std::string take_dir = RecordRightAngleTake(dir.path / "takes");
  // The automatic export wrote the analysis next to the take.
  const std::vector<std::string> auto_rows = ReadLines(fs::path(take_dir) / "take_motion.csv");
  ASSERT_EQ(auto_rows.size(), 31u);
  EXPECT_EQ(auto_rows[0], "frame,time_s,A-B_mm,B-C_mm,A-B-C_deg");
  EXPECT_TRUE(fs::exists(fs::path(take_dir) / "take_motion_stats.csv"));

  const fs::path analysis = dir.path / "motion.csv", bvh = dir.path / "rot.bvh";
  std::string out;
  ASSERT_EQ(Export(take_dir + " --analysis " + analysis.string() + " --bvh " + bvh.string() +
                       " --bvh-skeleton rotational",
                   &out),
            0)
      << out;
  const std::vector<std::string> rows = ReadLines(analysis);
  ASSERT_EQ(rows.size(), 31u);
  EXPECT_NE(rows[13].find(",,"), std::string::npos) << rows[13];  // C missing: empty cells
  const std::vector<std::string> stats = ReadLines(dir.path / "motion_stats.csv");
  ASSERT_EQ(stats.size(), 4u);
  EXPECT_EQ(stats[0], "quantity,unit,mean,std,min,max,samples");
  EXPECT_EQ(stats[3].rfind("A-B-C,deg,", 0), 0u) << stats[3];
  EXPECT_NE(stats[3].find(",29"), std::string::npos) << stats[3];  // 29 samples (one missing)
  const double mean_deg = std::stod(stats[3].substr(std::string("A-B-C,deg,").size()));
  EXPECT_NEAR(mean_deg, 90.0, 0.5);
  const std::vector<std::string> bvh_lines = ReadLines(bvh);
  ASSERT_GT(bvh_lines.size(), 10u);
  EXPECT_EQ(bvh_lines[1], "ROOT centroid");  // no reference, no pelvis markers
  std::string text;
  for (const auto& l : bvh_lines) text += l + "\n";
  EXPECT_NE(text.find("CHANNELS 3 Zrotation Xrotation Yrotation"), std::string::npos);

  // --one-euro changes the exported positions; without it they are raw.
  const fs::path raw_csv = dir.path / "raw.csv", smooth_csv = dir.path / "smooth.csv";
  out.clear();
  ASSERT_EQ(Export(take_dir + " --csv " + raw_csv.string(), &out), 0) << out;
  out.clear();
  ASSERT_EQ(Export(take_dir + " --csv " + smooth_csv.string() + " --one-euro 1,0", &out), 0) << out;
  EXPECT_NE(out.find("One-Euro"), std::string::npos) << out;
  EXPECT_NE(ReadLines(raw_csv)[20], ReadLines(smooth_csv)[20]);
  EXPECT_EQ(ReadLines(raw_csv)[1], ReadLines(smooth_csv)[1]);  // the first sample is kept

  out.clear();
  EXPECT_EQ(Export(take_dir + " --one-euro 1", &out), 2) << out;
  out.clear();
  EXPECT_EQ(Export(take_dir + " --bvh-skeleton bones", &out), 2) << out;
}

}  // namespace
}  // namespace mocap
