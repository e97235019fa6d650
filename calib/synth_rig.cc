#include "calib/synth_rig.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace mocap::calib {
namespace {

constexpr double kPi = 3.14159265358979323846;
double Rad(double deg) { return deg * kPi / 180.0; }

Status CheckOptions(const SynthRigOptions& o) {
  if (o.cameras < 1 || o.cameras > 64) return Error{"--cameras must be in 1..64"};
  if (!(o.radius_m > 0) || !std::isfinite(o.radius_m)) return Error{"--radius must be > 0"};
  if (!std::isfinite(o.height_m)) return Error{"--height must be finite"};
  if (!o.look_at_in_world.allFinite()) return Error{"--look-at must be finite"};
  if (!(o.hfov_deg > 1) || !(o.hfov_deg < 179)) return Error{"--hfov must be in (1, 179) degrees"};
  if (o.image_width < 2 || o.image_height < 2) return Error{"--size must be at least 2x2"};
  if (!std::isfinite(o.k1) || std::abs(o.k1) > 2) return Error{"--distortion must be in [-2, 2]"};
  return OkStatus();
}

}  // namespace

StatusOr<Camera> LookAt(const Eigen::Vector3d& center_in_world,
                        const Eigen::Vector3d& target_in_world, int image_width, int image_height,
                        double hfov_deg) {
  if ((target_in_world - center_in_world).norm() < 1e-9)
    return Error{"camera centre equals the look-at point"};
  const auto rotation = RotationCamFromWorldLookingAt(center_in_world, target_in_world);
  if (!rotation) return Error{"camera looks straight up or down: image up is undefined"};
  Camera cam;
  cam.image_width = image_width;
  cam.image_height = image_height;
  const double f = 0.5 * image_width / std::tan(0.5 * Rad(hfov_deg));
  cam.intrinsics = {f, f, 0.5 * (image_width - 1), 0.5 * (image_height - 1), 0};
  cam.rotation_cam_from_world = *rotation;
  cam.translation_cam_from_world = -cam.rotation_cam_from_world * center_in_world;
  return cam;
}

StatusOr<std::vector<Camera>> MakeSynthRig(const SynthRigOptions& o) {
  Status valid = CheckOptions(o);
  if (!valid) return Error{valid.error()};
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Camera> rig;
  for (int i = 0; i < o.cameras; ++i) {
    const double a = 2 * kPi * i / o.cameras;
    Eigen::Vector3d center(o.look_at_in_world.x() + o.radius_m * std::cos(a),
                           o.look_at_in_world.y() + o.radius_m * std::sin(a), o.height_m);
    if (o.jitter) center += o.jitter_position_m * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    auto cam = LookAt(center, o.look_at_in_world, o.image_width, o.image_height, o.hfov_deg);
    if (!cam) return Error{"camera " + std::to_string(i) + ": " + cam.error()};
    if (o.jitter) {
      const double s = Rad(o.jitter_angle_deg);
      const Eigen::Matrix3d turn = (Eigen::AngleAxisd(s * unit(rng), Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(s * unit(rng), Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(s * unit(rng), Eigen::Vector3d::UnitZ()))
                                       .toRotationMatrix();
      cam->rotation_cam_from_world = turn * cam->rotation_cam_from_world;
      cam->translation_cam_from_world = -cam->rotation_cam_from_world * center;
    }
    cam->distortion.k1 = o.k1;
    rig.push_back(std::move(*cam));
  }
  return rig;
}

}  // namespace mocap::calib
