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
#include "tests/testing/xvfb.h"

namespace mocap {
namespace {

TEST(LiveWindow, RendersLikeOsmesaAndClosesOnEscape) {
  testing::Xvfb xvfb;
  if (!xvfb.ok()) GTEST_SKIP() << xvfb.reason();
  auto window = LiveWindow::Open(640, 480);
  if (!window.ok())
    GTEST_SKIP() << "no OpenGL window on " << xvfb.display() << ": " << window.error();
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

  if (!testing::HaveProgram("xdotool")) GTEST_SKIP() << "xdotool is not installed: Esc not tested";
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
  if (saved)
    setenv("DISPLAY", restore.c_str(), 1);
  else
    unsetenv("DISPLAY");
}

}  // namespace
}  // namespace mocap
