#include "calib/synth_rig.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mocap::calib {
namespace {

TEST(MakeSynthRig, EveryCameraSeesTheLookAtPointAtTheImageCentre) {
  SynthRigOptions o;
  o.look_at_in_world = {0.5, -1.0, 1.0};
  auto rig = MakeSynthRig(o);
  ASSERT_TRUE(rig.ok()) << rig.error();
  ASSERT_EQ(rig->size(), 5u);
  for (const Camera& cam : *rig) {
    const auto pixel = cam.ProjectToPixel(o.look_at_in_world);
    ASSERT_TRUE(pixel.has_value());
    EXPECT_NEAR(pixel->x(), 319.5, 1e-9);
    EXPECT_NEAR(pixel->y(), 239.5, 1e-9);
    const Eigen::Vector3d c = cam.CenterInWorld();
    EXPECT_NEAR(c.z(), 2.0, 1e-12);
    EXPECT_NEAR(std::hypot(c.x() - 0.5, c.y() + 1.0), 6.0, 1e-12);
    // Image up is world up: a point above the look-at point appears higher (smaller y).
    const auto above = cam.ProjectToPixel(o.look_at_in_world + Eigen::Vector3d(0, 0, 0.5));
    ASSERT_TRUE(above.has_value());
    EXPECT_LT(above->y(), 239.5);
    EXPECT_NEAR(above->x(), 319.5, 1e-9);
  }
}

TEST(MakeSynthRig, HorizontalFieldOfViewGivesTheFocalLength) {
  SynthRigOptions o;
  o.hfov_deg = 90;
  o.image_width = 800;
  o.image_height = 600;
  auto rig = MakeSynthRig(o);
  ASSERT_TRUE(rig.ok());
  EXPECT_NEAR((*rig)[0].intrinsics.fx, 400.0, 1e-9);
  EXPECT_NEAR((*rig)[0].intrinsics.fy, 400.0, 1e-9);
  // A point at the edge of the field of view, in the horizontal plane of the camera, lands on
  // the image border.
  const Camera& cam = (*rig)[0];
  const Eigen::Vector3d dir = cam.rotation_cam_from_world.transpose() *
                              Eigen::Vector3d(1, 0, 1).normalized();  // 45 degrees right
  const auto pixel = cam.ProjectToPixel(cam.CenterInWorld() + 3.0 * dir);
  ASSERT_TRUE(pixel.has_value());
  EXPECT_NEAR(pixel->x(), 399.5 + 400.0, 1e-9);
}

TEST(MakeSynthRig, CamerasAreEvenlySpaced) {
  SynthRigOptions o;
  o.cameras = 4;
  auto rig = MakeSynthRig(o);
  ASSERT_TRUE(rig.ok());
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d a = (*rig)[i].CenterInWorld(), b = (*rig)[(i + 1) % 4].CenterInWorld();
    EXPECT_NEAR((a - b).norm(), 6.0 * std::sqrt(2.0), 1e-9);
  }
}

TEST(MakeSynthRig, JitterIsSmallAndSeeded) {
  SynthRigOptions o;
  o.jitter = true;
  o.seed = 7;
  auto a = MakeSynthRig(o), b = MakeSynthRig(o);
  o.seed = 8;
  auto c = MakeSynthRig(o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_TRUE((*a)[2].rotation_cam_from_world.isApprox((*b)[2].rotation_cam_from_world));
  EXPECT_FALSE((*a)[2].rotation_cam_from_world.isApprox((*c)[2].rotation_cam_from_world));
  for (const Camera& cam : *a) {
    const auto pixel = cam.ProjectToPixel(o.look_at_in_world);
    ASSERT_TRUE(pixel.has_value());
    // 1 degree per axis at 457 px focal length: within about 15 px of the centre.
    EXPECT_NEAR(pixel->x(), 319.5, 15);
    EXPECT_NEAR(pixel->y(), 239.5, 15);
    EXPECT_GT(std::abs(pixel->x() - 319.5) + std::abs(pixel->y() - 239.5), 1e-3);
  }
}

TEST(MakeSynthRig, RejectsBadValues) {
  SynthRigOptions o;
  o.cameras = 0;
  EXPECT_FALSE(MakeSynthRig(o).ok());
  o = {};
  o.hfov_deg = 180;
  EXPECT_FALSE(MakeSynthRig(o).ok());
  o = {};
  o.height_m = 1;  // at the look-at height: fine
  EXPECT_TRUE(MakeSynthRig(o).ok());
}

}  // namespace
}  // namespace mocap::calib
