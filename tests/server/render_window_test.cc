// The GLFW back-end under Xvfb: the live window opens with its title, renders frames, matches
// the OSMesa render of the same scene, and closes on Esc sent by xdotool (a real X key event
// through the server, not a test hook). Skips with a reason when no X server can be started.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include "server/render/live_window.h"
#include "server/render/offscreen_renderer.h"
#include "tests/server/render_test_scene.h"

namespace mocap {
namespace {

bool HaveProgram(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// An Xvfb of our own (so the test does not depend on the caller's DISPLAY), stopped at the end.
class XvfbServer {
 public:
  XvfbServer() {
    if (!HaveProgram("Xvfb")) {
      reason_ = "Xvfb is not installed (Debian package xvfb; scripts/setup installs it)";
      return;
    }
    // An explicit display number well above the ones xvfb-run -a and desktops use (other
    // X servers may come and go on this machine); Xvfb reports it on the pipe once it listens.
    for (int attempt = 0; attempt < 8 && display_.empty(); ++attempt) {
      const int number = 200 + static_cast<int>((getpid() * 7 + attempt * 13) % 700);
      Start(number);
    }
    if (display_.empty()) return;
    setenv("DISPLAY", display_.c_str(), 1);
  }
  ~XvfbServer() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  bool ok() const { return !display_.empty(); }
  void Start(int number) {
    int fds[2];
    if (pipe(fds) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      close(fds[0]);
      const std::string display = ":" + std::to_string(number), fd = std::to_string(fds[1]);
      execlp("Xvfb", "Xvfb", display.c_str(), "-displayfd", fd.c_str(), "-screen", "0",
             "1024x768x24", "-nolisten", "tcp", "-noreset", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(fds[1]);
    // Xvfb writes "N" then "\n" once it listens; read both (closing the pipe between the two
    // writes kills it with "Cannot write display number").
    std::string reported;
    char c = 0;
    while (reported.size() < 16 && read(fds[0], &c, 1) == 1 && c != '\n') reported += c;
    close(fds[0]);
    if (c == '\n' && std::atoi(reported.c_str()) == number) {
      display_ = ":" + std::to_string(number);
      return;
    }
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
    reason_ = "Xvfb did not start on :" + std::to_string(number);
  }
  const std::string& reason() const { return reason_; }
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_, reason_ = "cannot start Xvfb";
};

TEST(LiveWindow, RendersLikeOsmesaAndClosesOnEscape) {
  XvfbServer xvfb;
  if (!xvfb.ok()) GTEST_SKIP() << xvfb.reason();
  auto window = LiveWindow::Open(640, 480);
  if (!window.ok()) GTEST_SKIP() << "no OpenGL window on " << xvfb.display() << ": " << window.error();
  ASSERT_EQ((*window)->framebuffer_width(), 640);
  ASSERT_EQ((*window)->framebuffer_height(), 480);

  const Scene scene = testing::KnownScene();
  RenderView view;
  view.camera_index = 0;
  cv::Mat screenshot;
  for (int frame = 0; frame < 5; ++frame) {
    (*window)->PollKeys();
    screenshot = (*window)->Draw(scene, view, /*read_back=*/true);
  }
  ASSERT_EQ(screenshot.cols, 640);
  ASSERT_EQ(screenshot.rows, 480);

  // The same scene off-screen, in the same process (the contexts take turns on this thread).
  auto offscreen = OffscreenRenderer::Create(640, 480);
  ASSERT_TRUE(offscreen.ok()) << offscreen.error();
  const cv::Mat reference = (*offscreen)->Render(scene, view);
  cv::Mat diff;
  cv::absdiff(screenshot, reference, diff);
  const double mean_abs = cv::mean(diff)[0] + cv::mean(diff)[1] + cv::mean(diff)[2];
  std::cout << "window vs OSMesa: mean |difference| " << mean_abs / 3 << " (0..255)" << std::endl;
  EXPECT_LT(mean_abs / 3, 1.0) << "window and OSMesa renders differ";
  const Camera& cam = scene.cameras[0].camera_m;
  for (const auto& m : scene.markers) {
    const Eigen::Vector2d expected = *cam.ProjectToPixel(m->position_m);
    const auto centroid = testing::ColourCentroid(screenshot, expected, 8, 60, 230, 120);
    ASSERT_TRUE(centroid);
    EXPECT_LT((*centroid - expected).norm(), 1.0);
  }
  // The window still draws after the OSMesa context was current on this thread.
  EXPECT_FALSE((*window)->Draw(scene, view, true).empty());

  if (!HaveProgram("xdotool")) GTEST_SKIP() << "xdotool is not installed: Esc not tested";
  const std::string command = "DISPLAY=" + xvfb.display() + " xdotool search --sync --name '" +
                              LiveWindow::kTitle + "' key --window %1 Escape";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  bool closed = false, saw_escape = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (!closed && std::chrono::steady_clock::now() < deadline) {
    for (int key : (*window)->PollKeys()) saw_escape |= key == 27;
    (*window)->Draw(scene, view);
    closed = (*window)->ShouldClose();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(saw_escape);
  EXPECT_TRUE(closed);
}

TEST(LiveWindow, NoDisplayIsAClearErrorNotACrash) {
  const char* saved = std::getenv("DISPLAY");
  const std::string restore = saved ? saved : "";
  setenv("DISPLAY", ":9876", 1);  // nothing listens there
  auto window = LiveWindow::Open(320, 240);
  ASSERT_FALSE(window.ok());
  EXPECT_NE(window.error().find("--headless"), std::string::npos) << window.error();
  if (saved) setenv("DISPLAY", restore.c_str(), 1); else unsetenv("DISPLAY");
}

}  // namespace
}  // namespace mocap
