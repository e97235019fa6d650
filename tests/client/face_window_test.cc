// mocap-face's interactive mode under an Xvfb of its own: windows open, --markers preselects,
// keys 2 (start) and 3 (stop and save) through xdotool write a take with every marker, Esc quits.
// Skipped (with the reason) without Xvfb or xdotool.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <thread>

#include "tests/client/face_scene.h"
#include "tests/testing/xvfb.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(FaceWindow, KeysStartAndStopATakeThenEscapeQuits) {
  if (!testing::HaveProgram("Xvfb") || !testing::HaveProgram("xdotool")) {
    GTEST_SKIP() << "Xvfb or xdotool is not installed (scripts/setup installs them)";
  }
  testing::Xvfb xvfb(300);
  if (!xvfb.ok()) GTEST_SKIP() << xvfb.reason();
  const fs::path dir =
      fs::temp_directory_path() / ("mocap_face_window_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  const testing::FaceScene scene;
  {
    cv::VideoWriter writer((dir / "face.avi").string(), cv::CAP_OPENCV_MJPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                           cv::Size(scene.width, scene.height));
    ASSERT_TRUE(writer.isOpened());
    for (int f = 0; f < 400; ++f) writer.write(scene.Render(f % scene.period_frames));
  }
  std::ofstream(dir / "markers.yaml") << scene.MarkersYaml();
  const std::string env = "DISPLAY=" + xvfb.display() + " ";
  const std::string face =
      env + MOCAP_BIN_DIR "/mocap-face --source video:" + (dir / "face.avi").string() +
      " --markers " + (dir / "markers.yaml").string() + " --out " + (dir / "out").string() + " > " +
      (dir / "log.txt").string() + " 2>&1";
  int face_status = -1;
  std::atomic<bool> face_exited{false};
  std::thread run([&] {
    face_status = std::system(face.c_str());
    face_exited = true;
  });
  // `search --sync` waits for the window forever: bounded, so that a mocap-face that died (a
  // sanitizer report) fails the test in seconds instead of at ctest's timeout.
  const std::string key =
      env + "timeout 20 xdotool search --sync --name '^Original$' key --window %1 ";
  // A key sent while a loaded machine is still mapping the window can be lost: press again
  // until the log says it was taken (at most 20 s each).
  auto press_until = [&](const std::string& k, const std::string& logged) {
    for (int i = 0; i < 40 && !face_exited; ++i) {
      (void)std::system((key + k + " 2>/dev/null").c_str());
      for (int j = 0; j < 10; ++j) {
        if (ReadText(dir / "log.txt").find(logged) != std::string::npos) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    return false;
  };
  EXPECT_TRUE(press_until("2", "capture started")) << ReadText(dir / "log.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_TRUE(press_until("3", "frames ->")) << ReadText(dir / "log.txt");
  // Not checked: the window may vanish while xdotool still talks to it (BadWindow).
  (void)std::system((key + "Escape 2>/dev/null").c_str());
  run.join();
  const std::string log = ReadText(dir / "log.txt");
  EXPECT_NE(log.find("quit (Esc)"), std::string::npos) << log;
  EXPECT_TRUE(WIFEXITED(face_status) && WEXITSTATUS(face_status) == 0) << log;
  const std::string csv = ReadText(dir / "out/take_001.csv");
  ASSERT_FALSE(csv.empty()) << log;
  std::string header = "frame,time_s";
  for (const auto& m : scene.markers) header += "," + m.name + "_x," + m.name + "_y";
  EXPECT_EQ(csv.substr(0, csv.find('\n')), header);
  EXPECT_GE(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;  // a header and some frames
  EXPECT_NE(ReadText(dir / "out/take_001.bvh").find("ROOT nose"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "out/take_002.csv"));  // Esc after 3: nothing more to save
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace mocap
