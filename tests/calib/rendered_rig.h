// Test helper: a rig with known truth, its board images rendered (calib/board_render.h) and
// the board detected in them, ready for CalibrateRig. World metres, Z up; cameras at eye height
// on a line, looking at a board held about 2 m in front of them at varied positions and tilts.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <random>
#include <vector>

#include "calib/board_render.h"
#include "calib/rig.h"
#include "calib/synth_rig.h"

namespace mocap::calib::testing {

struct RenderedRig {
  std::vector<Camera> truth;
  std::vector<RigCameraInput> inputs;
  int moments = 0;
  int detections = 0;
};

inline Distortion TestDistortion(int i) {
  const double k1[] = {-0.28, -0.20, -0.12, -0.25, -0.16};
  return {k1[i % 5], 0.09 + 0.01 * (i % 3), 0.0008 * ((i % 2) ? 1 : -1), -0.0005, 0.0};
}

// `cameras` cameras spread over `spread_m` metres along world X, `poses` board poses.
inline RenderedRig MakeRenderedRig(int cameras, int poses, const BoardSpec& board,
                                   double spread_m = 1.2, uint64_t seed = 3,
                                   const RenderOptions& render = {},
                                   const std::string& image_dir = "") {
  RenderedRig rig;
  const Eigen::Vector3d target(0, 1.8, 1.1);
  for (int i = 0; i < cameras; ++i) {
    const double x = cameras == 1 ? 0 : -spread_m / 2 + spread_m * i / (cameras - 1);
    Camera cam = *LookAt({x, 0.05 * i, 1.4 + 0.05 * (i % 2)}, target, 640, 480, 62 + 2 * i);
    cam.intrinsics.cx += 4 * i - 3;
    cam.intrinsics.cy -= 3 * i - 2;
    cam.distortion = TestDistortion(i);
    rig.truth.push_back(cam);
    rig.inputs.push_back({"cam" + std::to_string(i), cv::Size(640, 480), {}});
  }
  std::vector<BoardRenderer> renderers;
  for (const Camera& cam : rig.truth) renderers.emplace_back(cam, render);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d board_centre((board.cols - 1) * board.square_m / 2,
                                     (board.rows - 1) * board.square_m / 2, 0);
  Eigen::Matrix3d facing;  // board X = world X, board Y = world -Z, board Z = world +Y
  facing << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  for (int p = 0; p < poses; ++p) {
    const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(0.75 * u(rng), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(0.75 * u(rng), Eigen::Vector3d::UnitX()) *
                                  Eigen::AngleAxisd(0.4 * u(rng), Eigen::Vector3d::UnitY()))
                                     .toRotationMatrix();
    const Eigen::Vector3d centre = target + Eigen::Vector3d(0.45 * u(rng), 0.4 * u(rng), 0.3 * u(rng));
    Eigen::Isometry3d world_from_board = Eigen::Isometry3d::Identity();
    world_from_board.linear() = tilt * facing;
    world_from_board.translation() = centre - world_from_board.linear() * board_centre;
    for (int c = 0; c < cameras; ++c) {
      const cv::Mat image = renderers[c].Render(board, world_from_board, seed * 1000 + p * 16 + c);
      if (!image_dir.empty()) {
        char name[64];
        std::snprintf(name, sizeof(name), "/cam%d/pose%02d.png", c, p);
        std::filesystem::create_directories(image_dir + "/cam" + std::to_string(c));
        cv::imwrite(image_dir + name, image);
      }
      auto detection = DetectBoard(image, board);
      std::optional<BoardView> view;
      if (detection) {
        view = BoardView{"pose" + std::to_string(p), detection->corners_px, detection->half_window_px};
        ++rig.detections;
      }
      rig.inputs[c].views.push_back(view);
    }
    ++rig.moments;
  }
  return rig;
}

inline double AngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / 3.14159265358979323846;
}

// Camera i's rotation and centre relative to camera 0.
inline Eigen::Matrix3d RelativeRotation(const Camera& ci, const Camera& c0) {
  return ci.rotation_cam_from_world * c0.rotation_cam_from_world.transpose();
}
inline Eigen::Vector3d CentreInCam0(const Camera& ci, const Camera& c0) {
  return c0.rotation_cam_from_world * (ci.CenterInWorld() - c0.CenterInWorld());
}

}  // namespace mocap::calib::testing
