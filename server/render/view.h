// Where the scene is seen from: the free orbit camera, or through one calibrated camera.
//
// Frames and units: world metres, Z up; angles in degrees; the orbit camera is turned into a
// distortion-free pinhole Camera of the viewport's size, so both kinds of view go through the
// same CPU projection (projector.h).
// Threading: plain values. Failure: FindViewCamera returns an Error listing the camera names.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/camera/camera.h"
#include "common/util/status.h"
#include "server/render/scene.h"

namespace mocap {

struct OrbitView {
  Eigen::Vector3d target_m{0, 0, 0.9};
  double distance_m = 7;
  double azimuth_deg = -60;   // from +X towards +Y, of the eye around the target
  double elevation_deg = 25;  // of the eye above the target's horizontal plane
  double fov_y_deg = 45;

  // Mouse: drag by (dx, dy) pixels; wheel by `steps` (positive: closer).
  void Orbit(double dx_px, double dy_px);
  void Pan(double dx_px, double dy_px, int viewport_height_px);
  void Zoom(double steps);
  Eigen::Vector3d EyeInWorld() const;
  // A pinhole camera (no distortion) looking at the target with world Z up on screen.
  Camera ToCamera(int width_px, int height_px) const;
};

struct RenderView {
  int camera_index = -1;  // -1: the free orbit view; else an index into Scene::cameras
  OrbitView orbit;
  bool is_free() const { return camera_index < 0; }
};

// "free" -> -1; a camera name -> its index. Error: "--view cam9: no such camera (have cam0 ...)".
StatusOr<int> FindViewCamera(const std::string& view_name, const std::vector<SceneCamera>& cameras);
// The name a view is shown under in the HUD and in file names.
std::string ViewName(const RenderView& view, const std::vector<SceneCamera>& cameras);
// An orbit view that shows the markers (or, without any, the cameras' working volume).
OrbitView FitOrbitView(const Scene& scene);

}  // namespace mocap
