// mocap-client as a process: its error paths (missing calibration or source: exit 1 naming what
// is missing; bad flags: exit 2 with one line), before any server is needed.
#include "tests/testing/run_command.h"
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace {

using mocap::testing::CommandResult;

CommandResult RunClient(const std::string& args) {
  const std::string command = std::string(MOCAP_BIN_DIR) + "/mocap-client " + args + " 2>&1";
  return mocap::testing::RunCommand(command);
}

int Lines(const std::string& text) { return int(std::count(text.begin(), text.end(), '\n')); }

std::string WriteCalibration() {
  const std::string path = ::testing::TempDir() + "/client_test_cam3.yaml";
  std::ofstream(path) << "%YAML:1.0\nimage_width: 64\nimage_height: 48\n"
                         "camera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                         "  data: [50, 0, 31.5, 0, 50, 23.5, 0, 0, 1]\n"
                         "distortion_coefficients: !!opencv-matrix\n  rows: 5\n  cols: 1\n"
                         "  dt: d\n  data: [0, 0, 0, 0, 0]\n"
                         "rotation: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                         "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
                         "translation: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n"
                         "  data: [0, 0, 0]\n";
  return path;
}

TEST(ClientCommand, MissingCalibrationExitsOneNamingIt) {
  const CommandResult run =
      RunClient("--calib /nonexistent/cam7.yaml --source images:/nonexistent/%04d.png");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("/nonexistent/cam7.yaml"), std::string::npos) << run.output;
}

TEST(ClientCommand, MissingSourceExitsOneNamingIt) {
  const CommandResult run =
      RunClient("--calib " + WriteCalibration() + " --source video:/nonexistent/take.avi");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("/nonexistent/take.avi"), std::string::npos) << run.output;
}

TEST(ClientCommand, MissingInitFileExitsOneNamingIt) {
  const std::string dir = ::testing::TempDir();
  // A one-frame image sequence: a black 64x48 PGM is enough for the source to open.
  std::ofstream(dir + "/client_test_0000.pgm", std::ios::binary) << "P5\n64 48\n255\n"
                                                                 << std::string(64 * 48, '\0');
  const CommandResult run = RunClient("--calib " + WriteCalibration() + " --source images:" + dir +
                                      "/client_test_%04d.pgm --init /nonexistent/init.yaml");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("/nonexistent/init.yaml"), std::string::npos) << run.output;
}

TEST(ClientCommand, UnknownFlagExitsTwoWithOneLine) {
  const CommandResult run = RunClient("--calib x.yaml --source synth:x.c3d --no-such-flag");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_EQ(Lines(run.output), 1) << run.output;
}

TEST(ClientCommand, BadValuesExitTwo) {
  for (const char* args :
       {"--calib a.yaml --source synth:x --server nocolon",
        "--calib a.yaml --source synth:x --server host:99999",
        "--calib a.yaml --source synth:x --threshold 300",
        "--calib a.yaml --source synth:x --init i.yaml --auto-init", "--source synth:x"}) {
    const CommandResult run = RunClient(args);
    EXPECT_EQ(run.exit_code, 2) << args << "\n" << run.output;
    EXPECT_EQ(Lines(run.output), 1) << args << "\n" << run.output;
  }
}

TEST(ClientCommand, GuiWithoutDisplayExitsOne) {
  const std::string dir = ::testing::TempDir();
  std::ofstream(dir + "/client_gui_0000.pgm", std::ios::binary) << "P5\n64 48\n255\n"
                                                                << std::string(64 * 48, '\0');
  if (std::getenv("DISPLAY") != nullptr) GTEST_SKIP() << "a display is available";
  const CommandResult no_display = RunClient(
      "--calib " + WriteCalibration() + " --source images:" + dir + "/client_gui_%04d.pgm --gui");
  EXPECT_EQ(no_display.exit_code, 1) << no_display.output;
  EXPECT_NE(no_display.output.find("display"), std::string::npos) << no_display.output;
}

}  // namespace
