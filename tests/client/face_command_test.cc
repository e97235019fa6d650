// mocap-face end to end: a synthetic face video (MJPG .avi) through the headless command, the
// take files it writes (CSV cells, BVH frames and joints), take numbering, errors.
#include "tests/testing/run_command.h"
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/client/face_scene.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;
using testing::FaceScene;

using CommandRun = mocap::testing::CommandResult;

CommandRun RunFace(const std::string& args) {
  const std::string command = "env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(MOCAP_BIN_DIR) +
                              "/mocap-face " + args + " 2>&1";
  return mocap::testing::RunCommand(command);
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(ReadText(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    size_t start = 0;
    for (size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1) {
      cells.push_back(line.substr(start, comma - start));
    }
    cells.push_back(line.substr(start));
    rows.push_back(cells);
  }
  return rows;
}

class FaceCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mocap_face_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "out");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Writes the scene as DIR/face.avi (MJPG, 25 fps) and DIR/markers.yaml; returns the args.
  std::string WriteScene(const FaceScene& scene, int frames) {
    const std::string video = (dir_ / "face.avi").string();
    cv::VideoWriter writer(video, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                           25, cv::Size(scene.width, scene.height),
                           {cv::VIDEOWRITER_PROP_QUALITY, 95});
    EXPECT_TRUE(writer.isOpened());
    for (int f = 0; f < frames; ++f) writer.write(scene.Render(f));
    writer.release();
    std::ofstream(dir_ / "markers.yaml") << scene.MarkersYaml();
    return "--headless --source video:" + video + " --markers " + (dir_ / "markers.yaml").string() +
           " --out " + (dir_ / "out").string();
  }

  fs::path dir_;
};

TEST_F(FaceCommand, HeadlessTakeMatchesTheTruthWithinOnePixel) {
  const FaceScene scene;  // moving head; three rigid_ markers: compensated positions
  constexpr int kFrames = 40;
  const CommandRun run = RunFace(WriteScene(scene, kFrames));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto rows = ReadCsv(dir_ / "out/take_001.csv");
  ASSERT_EQ(rows.size(), kFrames + 1u);
  ASSERT_EQ(rows[0].size(), 2 + 2 * scene.markers.size());
  EXPECT_EQ(rows[0][0], "frame");
  EXPECT_EQ(rows[0][1], "time_s");
  EXPECT_EQ(rows[0][2], "nose_x");
  EXPECT_EQ(rows[0][11], "chin_y");
  double worst_px = 0;
  for (int f = 0; f < kFrames; ++f) {
    const auto& row = rows[f + 1];
    EXPECT_EQ(std::stoi(row[0]), f);
    EXPECT_NEAR(std::stod(row[1]), f * 0.04, 1e-3);
    for (size_t m = 0; m < scene.markers.size(); ++m) {
      ASSERT_FALSE(row[2 + 2 * m].empty()) << "frame " << f << " " << scene.markers[m].name;
      const cv::Point2d truth(scene.InHead(f, m).x - scene.InHead(f, 0).x,
                              scene.InHead(f, 0).y - scene.InHead(f, m).y);
      const cv::Point2d got(std::stod(row[2 + 2 * m]), std::stod(row[3 + 2 * m]));
      worst_px = std::max(worst_px, cv::norm(got - truth));
    }
  }
  EXPECT_LT(worst_px, 1.0);
  std::cout << "MJPG video, compensated, worst error: " << worst_px << " px\n";

  const std::string bvh = ReadText(dir_ / "out/take_001.bvh");
  EXPECT_NE(bvh.find("ROOT nose\n"), std::string::npos);
  for (size_t m = 1; m < scene.markers.size(); ++m) {
    EXPECT_NE(bvh.find("JOINT " + scene.markers[m].name + "\n"), std::string::npos);
  }
  EXPECT_NE(bvh.find("Frames: 40\nFrame Time: 0.040000000\n"), std::string::npos) << bvh;
  const size_t channels_per_frame = 3 * scene.markers.size();
  std::istringstream motion(bvh.substr(bvh.find("Frame Time")));
  std::string line;
  std::getline(motion, line);
  int frame_lines = 0;
  while (std::getline(motion, line)) {
    std::istringstream values(line);
    size_t count = 0;
    for (double v; values >> v;) ++count;
    EXPECT_EQ(count, channels_per_frame);
    ++frame_lines;
  }
  EXPECT_EQ(frame_lines, kFrames);
}

TEST_F(FaceCommand, WithoutRigidMarkersPositionsFollowTheImageWithinOnePixel) {
  FaceScene scene;  // moving head, no compensation: relative to the nose in the image
  for (auto& marker : scene.markers) {
    if (marker.name.rfind("rigid_", 0) == 0) marker.name = marker.name.substr(6);
  }
  constexpr int kFrames = 40;
  const CommandRun run = RunFace(WriteScene(scene, kFrames) + " --scale 0.5");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto rows = ReadCsv(dir_ / "out/take_001.csv");
  ASSERT_EQ(rows.size(), kFrames + 1u);
  EXPECT_EQ(rows[0][4], "forehead_x");
  double worst_px = 0;
  for (int f = 0; f < kFrames; ++f) {
    for (size_t m = 0; m < scene.markers.size(); ++m) {
      const cv::Point2d truth(scene.Truth(f, m).x - scene.Truth(f, 0).x,
                              scene.Truth(f, 0).y - scene.Truth(f, m).y);
      const auto& row = rows[f + 1];
      ASSERT_FALSE(row[2 + 2 * m].empty()) << "frame " << f << " " << scene.markers[m].name;
      const cv::Point2d got(std::stod(row[2 + 2 * m]) / 0.5, std::stod(row[3 + 2 * m]) / 0.5);
      worst_px = std::max(worst_px, cv::norm(got - truth));
    }
  }
  EXPECT_LT(worst_px, 1.0);
  std::cout << "MJPG video, uncompensated, worst error: " << worst_px << " px\n";
}

TEST_F(FaceCommand, TakesAreNumberedAndNeverOverwritten) {
  const std::string args = WriteScene(FaceScene(), 12);
  ASSERT_EQ(RunFace(args).exit_code, 0);
  const std::string first = ReadText(dir_ / "out/take_001.csv");
  const CommandRun second = RunFace(args + " --frames 5 --scale 0.5");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_EQ(ReadText(dir_ / "out/take_001.csv"), first);
  EXPECT_EQ(ReadCsv(dir_ / "out/take_001.csv").size(), 13u);
  EXPECT_EQ(ReadCsv(dir_ / "out/take_002.csv").size(), 6u);
  EXPECT_TRUE(fs::exists(dir_ / "out/take_002.bvh"));
  EXPECT_NE(ReadText(dir_ / "out/take_002.bvh").find("Frames: 5\n"), std::string::npos);
}

TEST_F(FaceCommand, SmoothWritesASmoothCsvAndKeepsTheRawOne) {
  const std::string args = WriteScene(FaceScene(), 12);
  ASSERT_EQ(RunFace(args).exit_code, 0);
  const CommandRun run = RunFace(args + " --smooth");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(ReadText(dir_ / "out/take_002.csv"), ReadText(dir_ / "out/take_001.csv"));
  const auto smooth = ReadCsv(dir_ / "out/take_002.smooth.csv");
  ASSERT_EQ(smooth.size(), 13u);
  EXPECT_EQ(smooth[0], ReadCsv(dir_ / "out/take_001.csv")[0]);
  EXPECT_NE(ReadText(dir_ / "out/take_002.smooth.csv"), ReadText(dir_ / "out/take_002.csv"));
  EXPECT_NE(ReadText(dir_ / "out/take_002.bvh"), ReadText(dir_ / "out/take_001.bvh"));
}

TEST_F(FaceCommand, AMarkerLeavingTheFrameHasEmptyCells) {
  FaceScene scene;
  scene.rotation_amplitude_rad = 0;
  scene.translation_amplitude_px = 0;
  scene.period_frames = 240;
  scene.markers[4].expression_amplitude_px = {0, 300};  // the chin leaves at the bottom
  const CommandRun run = RunFace(WriteScene(scene, 60));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto rows = ReadCsv(dir_ / "out/take_001.csv");
  ASSERT_EQ(rows.size(), 61u);
  int lost = 0;
  for (int f = 0; f < 60; ++f) {
    const double chin_y = scene.Truth(f, 4).y;
    const bool empty = rows[f + 1][10].empty() && rows[f + 1][11].empty();
    if (chin_y < scene.height - scene.radius_px - 1) {
      EXPECT_FALSE(empty) << "frame " << f;
    }
    if (chin_y > scene.height + scene.radius_px) {
      EXPECT_TRUE(empty) << "frame " << f;
      ++lost;
    }
    EXPECT_FALSE(rows[f + 1][4].empty());  // the others are still there
  }
  EXPECT_GT(lost, 0);
  // In the BVH the chin keeps its last position: every frame has all channels.
  const std::string bvh = ReadText(dir_ / "out/take_001.bvh");
  EXPECT_NE(bvh.find("Frames: 60\n"), std::string::npos);
}

TEST_F(FaceCommand, ClearErrors) {
  CommandRun run = RunFace("--source video:/no/such.avi");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("--headless"), std::string::npos) << run.output;
  run = RunFace("--headless --source video:/no/such.avi");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  WriteScene(FaceScene(), 3);
  const std::string video = " --headless --source video:" + (dir_ / "face.avi").string();
  std::ofstream(dir_ / "bad.yaml") << "markers: [{name: nose}]\n";
  run = RunFace(video + " --markers " + (dir_ / "bad.yaml").string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("bad.yaml: markers[0]"), std::string::npos) << run.output;
  run = RunFace(video + " --markers " + (dir_ / "markers.yaml").string() + " --out " +
                (dir_ / "missing").string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("does not exist"), std::string::npos) << run.output;
  run = RunFace("--headless --source video:/no/such.avi --markers " +
                (dir_ / "markers.yaml").string());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("no such file"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace mocap
