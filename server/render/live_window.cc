// GLFW only: this translation unit must not include OSMesa headers (gl_api.h says why).
#include "server/render/live_window.h"

#include <GLFW/glfw3.h>

#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "server/render/scene_renderer.h"

namespace mocap {
namespace {

std::string g_glfw_error;
void OnGlfwError(int, const char* description) { g_glfw_error = description; }

int KeyChar(int key) {
  switch (key) {
    case GLFW_KEY_1: return '1';
    case GLFW_KEY_2: return '2';
    case GLFW_KEY_3: return '3';
    case GLFW_KEY_C: return 'C';
    case GLFW_KEY_N: return 'N';
    case GLFW_KEY_H: return 'H';
    case GLFW_KEY_ESCAPE: return 27;
    default: return 0;
  }
}

}  // namespace

StatusOr<std::unique_ptr<LiveWindow>> LiveWindow::Open(int width_px, int height_px,
                                                       const std::string& title) {
  glfwSetErrorCallback(OnGlfwError);
  const char* display = std::getenv("DISPLAY");
  const std::string hint = " (DISPLAY=" + std::string(display ? display : "unset") +
                           "); run with --headless, and --snapshot-every N --snapshot-dir DIR "
                           "for pictures";
  if (glfwInit() != GLFW_TRUE) return Error{"no display available: " + g_glfw_error + hint};
  std::unique_ptr<LiveWindow> w(new LiveWindow());
  glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 2);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 1);
  w->window_ = glfwCreateWindow(width_px, height_px, title.c_str(), nullptr, nullptr);
  if (w->window_ == nullptr) {
    glfwTerminate();
    return Error{"cannot open an OpenGL window: " + g_glfw_error + hint};
  }
  glfwSetWindowUserPointer(w->window_, w.get());
  glfwSetKeyCallback(w->window_, OnKey);
  glfwSetCursorPosCallback(w->window_, OnCursor);
  glfwSetScrollCallback(w->window_, OnScroll);
  glfwMakeContextCurrent(w->window_);
  glfwSwapInterval(1);
  auto api = LoadGlApi([](const char* name) { return glfwGetProcAddress(name); });
  if (!api.ok()) return Error{"GLFW: " + api.error()};
  w->renderer_ = std::make_unique<SceneRenderer>(*api);
  return w;
}

LiveWindow::LiveWindow() = default;

LiveWindow::~LiveWindow() {
  if (window_ == nullptr) return;
  glfwMakeContextCurrent(window_);
  if (renderer_) renderer_->Release();
  glfwMakeContextCurrent(nullptr);
  glfwDestroyWindow(window_);
  glfwTerminate();
}

void LiveWindow::OnKey(GLFWwindow* window, int key, int, int action, int) {
  if (action != GLFW_PRESS) return;
  auto* self = static_cast<LiveWindow*>(glfwGetWindowUserPointer(window));
  const int c = KeyChar(key);
  if (c == 0) return;
  self->keys_.push_back(c);
  if (c == 27) glfwSetWindowShouldClose(window, GLFW_TRUE);
}

void LiveWindow::OnCursor(GLFWwindow* window, double x, double y) {
  auto* self = static_cast<LiveWindow*>(glfwGetWindowUserPointer(window));
  const double dx = self->have_cursor_ ? x - self->last_x_ : 0;
  const double dy = self->have_cursor_ ? y - self->last_y_ : 0;
  self->last_x_ = x;
  self->last_y_ = y;
  self->have_cursor_ = true;
  if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS) {
    self->mouse_.orbit_dx_px += dx;
    self->mouse_.orbit_dy_px += dy;
  } else if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
             glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS) {
    self->mouse_.pan_dx_px += dx;
    self->mouse_.pan_dy_px += dy;
  }
}

void LiveWindow::OnScroll(GLFWwindow* window, double, double dy) {
  static_cast<LiveWindow*>(glfwGetWindowUserPointer(window))->mouse_.zoom_steps += dy;
}

std::vector<int> LiveWindow::PollKeys() {
  glfwPollEvents();
  std::vector<int> keys;
  keys.swap(keys_);
  return keys;
}

MouseInput LiveWindow::TakeMouse() {
  const MouseInput input = mouse_;
  mouse_ = MouseInput{};
  return input;
}

bool LiveWindow::ShouldClose() const { return glfwWindowShouldClose(window_) == GLFW_TRUE; }

int LiveWindow::framebuffer_width() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return w;
}

int LiveWindow::framebuffer_height() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  return h;
}

cv::Mat LiveWindow::Draw(const Scene& scene, const RenderView& view, bool read_back) {
  // Re-bind even if GLFW thinks it is current: an OSMesa context may have been current since.
  glfwMakeContextCurrent(nullptr);
  glfwMakeContextCurrent(window_);
  const int w = framebuffer_width(), h = framebuffer_height();
  cv::Mat bgr;
  if (w <= 0 || h <= 0) return bgr;  // minimized
  renderer_->Draw(scene, view, w, h);
  if (read_back) {
    const GlApi& gl = renderer_->gl();
    gl.Finish();
    cv::Mat rgba(h, w, CV_8UC4);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl.ReadBuffer(GL_BACK);
    gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
    cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
    cv::flip(bgr, bgr, 0);
  }
  glfwSwapBuffers(window_);
  return bgr;
}

}  // namespace mocap
