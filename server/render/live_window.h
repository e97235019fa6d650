// The live back-end: a GLFW window (title "MOCAP: A Cheap Approach" by default) with a legacy
// OpenGL context, drawing with the same code as the off-screen renderer (scene_renderer.h).
//
// Input: key presses are queued as characters ('1', '2', '3', 'C', 'N', 'H', 27 for Esc; see
// viewer_state.h); Esc also marks the window for closing. Mouse: left drag orbits, right or
// middle drag pans, the wheel zooms; TakeMouse() returns what happened since the last call.
// Threading: GLFW requires the main thread: open, poll and draw only there. Draw makes the
// window's context current each time (an OSMesa renderer may share the thread).
// Failure: Open returns an Error (never crashes) when no display can be opened, saying to use
// --headless.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/util/status.h"
#include "server/render/scene.h"
#include "server/render/view.h"

struct GLFWwindow;

namespace mocap {

class SceneRenderer;

struct MouseInput {
  double orbit_dx_px = 0, orbit_dy_px = 0;
  double pan_dx_px = 0, pan_dy_px = 0;
  double zoom_steps = 0;
};

class LiveWindow {
 public:
  static constexpr const char* kTitle = "MOCAP: A Cheap Approach";
  static StatusOr<std::unique_ptr<LiveWindow>> Open(int width_px, int height_px,
                                                    const std::string& title = kTitle);
  ~LiveWindow();
  LiveWindow(const LiveWindow&) = delete;
  LiveWindow& operator=(const LiveWindow&) = delete;

  // Processes window events; returns the keys pressed since the last call.
  std::vector<int> PollKeys();
  MouseInput TakeMouse();
  bool ShouldClose() const;
  // Renders the scene into the back buffer; with `read_back`, returns it as BGR (row 0 at the
  // top) before swapping; then swaps.
  cv::Mat Draw(const Scene& scene, const RenderView& view, bool read_back = false);
  int framebuffer_width() const;
  int framebuffer_height() const;

 private:
  LiveWindow();
  static void OnKey(GLFWwindow* window, int key, int scancode, int action, int mods);
  static void OnCursor(GLFWwindow* window, double x, double y);
  static void OnScroll(GLFWwindow* window, double dx, double dy);

  GLFWwindow* window_ = nullptr;
  std::unique_ptr<SceneRenderer> renderer_;
  std::vector<int> keys_;
  MouseInput mouse_;
  double last_x_ = 0, last_y_ = 0;
  bool have_cursor_ = false;
};

}  // namespace mocap
