// The mocap-calib executable end to end: sub-commands, --json, bad input (clear error naming
// the file, non-zero exit, no output file left behind).
#include "tests/testing/run_command.h"
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "common/camera/camera_io.h"

namespace {

namespace fs = std::filesystem;

using mocap::testing::CommandResult;

CommandResult Calib(const std::string& args, bool with_stderr = true) {
  const std::string command = std::string(MOCAP_BIN_DIR) + "/mocap-calib " + args +
                              (with_stderr ? " 2>&1" : " 2>/dev/null");
  return mocap::testing::RunCommand(command);
}

class CalibCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("calib_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

const std::string kData = std::string(MOCAP_TEST_DATA_DIR) + "/chessboard";

TEST_F(CalibCli, EverySubCommandHasHelp) {
  for (const char* sub : {"intrinsic", "live", "extrinsic", "rig", "import-matlab", "check",
                          "synth-rig"}) {
    const auto run = Calib(std::string(sub) + " --help");
    EXPECT_EQ(run.exit_code, 0) << sub << ": " << run.output;
    EXPECT_NE(run.output.find("Usage: mocap-calib " + std::string(sub)), std::string::npos)
        << run.output;
  }
  const auto bad = Calib("rig --no-such-flag");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

TEST_F(CalibCli, SynthRigThenCheckAsJson) {
  auto run = Calib("synth-rig --cameras 3 --radius 4 --height 2.5 --look-at 1,2,1 -o " +
                   Path("rig"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(fs::exists(Path("rig/cam" + std::to_string(i) + ".yaml")));
  run = Calib("check --json --camera " + Path("rig"), false);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(run.output);
  ASSERT_EQ(json["cameras"].size(), 3u);
  EXPECT_NEAR(json["cameras"][0]["center_in_world_m"][0].get<double>(), 5.0, 1e-9);
  EXPECT_NEAR(json["cameras"][0]["center_in_world_m"][2].get<double>(), 2.5, 1e-9);
  ASSERT_EQ(json["baselines"].size(), 3u);
  EXPECT_NEAR(json["baselines"][0]["distance_m"].get<double>(), 4.0 * std::sqrt(3.0), 1e-6);
}

TEST_F(CalibCli, IntrinsicWritesCameraAndReport) {
  const auto run = Calib("intrinsic --images '" + kData + "/left0*.jpg' --board 9x6 --square 0.025 -o " +
                         Path("cam.yaml") + " --report " + Path("report.png"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("[9/9] left09.jpg: 54 corners"), std::string::npos) << run.output;
  auto cam = mocap::ReadCameraFile(Path("cam.yaml"));
  ASSERT_TRUE(cam.ok()) << cam.error();
  EXPECT_EQ(cam->image_width, 640);
  EXPECT_TRUE(cam->rms_px.has_value());
  EXPECT_GT(fs::file_size(Path("report.png")), 1000u);
}

TEST_F(CalibCli, WrongBoardSizeFailsWithoutOutput) {
  const auto run = Calib("intrinsic --images '" + kData + "/left0[1-3].jpg' --board 8x8 --square 0.025 -o " +
                         Path("cam.yaml"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("not found in any"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("left01.jpg"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(Path("cam.yaml")));
}

TEST_F(CalibCli, UnreadableImageNamesTheFile) {
  std::ofstream(Path("broken.jpg")) << "not a jpeg";
  const auto run = Calib("intrinsic --images " + Path("broken.jpg") + " --square 0.025 -o " + Path("cam.yaml"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(Path("broken.jpg")), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(Path("cam.yaml")));
}

TEST_F(CalibCli, CheckNamesTheFileAndTheMissingKey) {
  std::ofstream(Path("bad.yaml")) << "%YAML:1.0\nimage_width: 640\nimage_height: 480\n";
  const auto run = Calib("check --camera " + Path("bad.yaml"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(Path("bad.yaml")), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("camera_matrix"), std::string::npos) << run.output;
}

TEST_F(CalibCli, RigWithDifferentImageCountsNamesBothCameras) {
  const auto run = Calib("rig --board 9x6 --square 0.025 --camera left='" + kData +
                         "/left0*.jpg' --camera right='" + kData + "/left1*.jpg' -o " + Path("rig"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("camera 'right' has 4 images but camera 'left' has 9"), std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(Path("rig")));
}

TEST_F(CalibCli, LiveWithoutDisplayFailsClearly) {
  const auto headless = Calib("live --source 0 --square 0.025 -o " + Path("cam.yaml"));
  if (std::getenv("DISPLAY") == nullptr || *std::getenv("DISPLAY") == '\0') {
    EXPECT_EQ(headless.exit_code, 1) << headless.output;
    EXPECT_NE(headless.output.find("needs a display"), std::string::npos) << headless.output;
  }
  EXPECT_EQ(headless.exit_code, 1) << headless.output;
  EXPECT_FALSE(fs::exists(Path("cam.yaml")));
}

TEST_F(CalibCli, ImportMatlab) {
  std::ofstream(Path("Extrinsic.txt")) << "0:100\n1:-50\n2:3000\n3:1\n4:0\n5:0\n6:0\n7:1\n8:0\n"
                                          "9:0\n10:0\n11:1\n12:800\n13:320\n14:810\n15:240\n";
  const auto run = Calib("import-matlab " + Path("Extrinsic.txt") + " --image-size 640x480 -o " +
                         Path("cam.yaml") + " --json", false);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto json = nlohmann::json::parse(run.output);
  EXPECT_DOUBLE_EQ(json["fx_px"].get<double>(), 800.0);
  auto cam = mocap::ReadCameraFile(Path("cam.yaml"));
  ASSERT_TRUE(cam.ok()) << cam.error();
  EXPECT_NEAR(cam->InUnits(mocap::LengthUnit::kMetre).translation_cam_from_world.z(), 3.0, 1e-12);
  EXPECT_EQ(Calib("import-matlab " + Path("nothing.txt") + " --image-size 640x480 -o " +
                  Path("x.yaml")).exit_code, 1);
  EXPECT_FALSE(fs::exists(Path("x.yaml")));
}

}  // namespace
