#include "common/camera/camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

using testing::LookAtCamera;

Camera DistortedCamera() {
  return LookAtCamera({4, 1, 2}, {0, 0, 1}, 600, {-0.25, 0.08, 0.001, -0.0015, -0.01});
}

TEST(Camera, ProjectionMatrixIsKTimesRt) {
  const Camera cam = LookAtCamera({5, 0, 2}, {0, 0, 1});
  const Eigen::Vector3d point(0.3, -0.2, 1.4);
  const Eigen::Vector3d h = cam.ProjectionMatrix() * point.homogeneous();
  const auto pixel = cam.ProjectToPixel(point);
  ASSERT_TRUE(pixel);
  EXPECT_NEAR((h.hnormalized() - *pixel).norm(), 0, 1e-9);
}

TEST(RotationCamFromWorldLookingAt, AxisOnTheTargetAndWorldUpUpInTheImage) {
  const Eigen::Vector3d center(4, -3, 2), target(0, 0, 1);
  const auto r = RotationCamFromWorldLookingAt(center, target);
  ASSERT_TRUE(r);
  EXPECT_NEAR((*r * r->transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(r->determinant(), 1, 1e-12);
  EXPECT_NEAR((r->row(2).transpose() - (target - center).normalized()).norm(), 0, 1e-12);
  EXPECT_LT((*r * Eigen::Vector3d::UnitZ()).y(), 0);           // world up is image up (camera -Y)
  EXPECT_NEAR((*r * Eigen::Vector3d::UnitZ()).x(), 0, 1e-12);  // and never sideways
  EXPECT_FALSE(RotationCamFromWorldLookingAt(center, center));
  EXPECT_FALSE(RotationCamFromWorldLookingAt({0, 0, 5}, {0, 0, 1}));  // straight down
}

TEST(Camera, CenterInWorld) {
  const Camera cam = LookAtCamera({5, -1, 2}, {0, 0, 1});
  EXPECT_NEAR((cam.CenterInWorld() - Eigen::Vector3d(5, -1, 2)).norm(), 0, 1e-12);
}

TEST(Camera, ProjectMatchesOpenCV) {
  const Camera cam = DistortedCamera();
  const std::vector<cv::Point3d> points = {{0, 0, 1}, {0.5, 0.8, 0.2}, {-0.7, -1.2, 1.9}};
  cv::Mat k(3, 3, CV_64F), r(3, 3, CV_64F), t(3, 1, CV_64F);
  const Eigen::Matrix3d ke = cam.intrinsics.K();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      k.at<double>(i, j) = ke(i, j);
      r.at<double>(i, j) = cam.rotation_cam_from_world(i, j);
    }
    t.at<double>(i) = cam.translation_cam_from_world[i];
  }
  const Distortion& d = cam.distortion;
  const cv::Mat dist = (cv::Mat_<double>(5, 1) << d.k1, d.k2, d.p1, d.p2, d.k3);
  cv::Mat rvec;
  cv::Rodrigues(r, rvec);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, rvec, t, k, dist, expected);
  for (size_t i = 0; i < points.size(); ++i) {
    const auto pixel = cam.ProjectToPixel({points[i].x, points[i].y, points[i].z});
    ASSERT_TRUE(pixel);
    EXPECT_NEAR(pixel->x(), expected[i].x, 1e-6);
    EXPECT_NEAR(pixel->y(), expected[i].y, 1e-6);
  }
}

TEST(Camera, ProjectionJacobianMatchesCentralDifferences) {
  Camera cam = DistortedCamera();
  cam.intrinsics.skew = 1.5;
  for (const Eigen::Vector3d& point : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.5, 0.8, 0.2),
                                       Eigen::Vector3d(-0.7, -1.2, 1.9)}) {
    Eigen::Matrix<double, 2, 3> jacobian;
    const auto pixel = cam.ProjectToPixel(point, &jacobian);
    ASSERT_TRUE(pixel);
    EXPECT_NEAR((*pixel - *cam.ProjectToPixel(point)).norm(), 0, 1e-12);
    constexpr double kStep = 1e-6;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d step = kStep * Eigen::Vector3d::Unit(c);
      const Eigen::Vector2d numeric =
          (*cam.ProjectToPixel(point + step) - *cam.ProjectToPixel(point - step)) / (2 * kStep);
      EXPECT_NEAR((jacobian.col(c) - numeric).norm(), 0, 1e-5 * numeric.norm()) << c;
    }
  }
  Eigen::Matrix<double, 2, 3> unused;
  EXPECT_FALSE(cam.ProjectToPixel({4, 1, 2} /* its centre */, &unused));
}

TEST(Camera, UndistortInvertsDistort) {
  const Camera cam = DistortedCamera();
  for (double x = -0.5; x <= 0.5; x += 0.1) {
    for (double y = -0.4; y <= 0.4; y += 0.1) {
      const Eigen::Vector2d normalized(x, y);
      const Eigen::Vector2d pixel = cam.PixelFromNormalized(normalized);
      const auto back = cam.NormalizedFromPixel(pixel);
      ASSERT_TRUE(back) << x << " " << y;
      EXPECT_NEAR((*back - normalized).norm(), 0, 1e-10);
    }
  }
}

TEST(Camera, UndistortPixelOfIdealCameraIsIdentity) {
  const Camera cam = LookAtCamera({5, 0, 2}, {0, 0, 1});
  const auto ideal = cam.UndistortPixel({100.25, 400.75});
  ASSERT_TRUE(ideal);
  EXPECT_NEAR((*ideal - Eigen::Vector2d(100.25, 400.75)).norm(), 0, 1e-12);
}

TEST(Camera, PointBehindCameraDoesNotProject) {
  const Camera cam = LookAtCamera({5, 0, 2}, {0, 0, 1});
  EXPECT_FALSE(cam.ProjectToPixel({10, 0, 2}));
  EXPECT_FALSE(cam.ProjectToPixel(cam.CenterInWorld()));
}

TEST(Camera, NanPixelDoesNotUndistort) {
  const Camera cam = DistortedCamera();
  EXPECT_FALSE(cam.NormalizedFromPixel({std::nan(""), 3}));
}

TEST(Camera, UnitConversionKeepsProjection) {
  Camera cam = LookAtCamera({5, 0, 2}, {0, 0, 1});
  const auto in_m = cam.ProjectToPixel({0.1, 0.2, 0.3});
  const Camera mm = cam.InUnits(LengthUnit::kMillimetre);
  const auto in_mm = mm.ProjectToPixel({100, 200, 300});
  ASSERT_TRUE(in_m && in_mm);
  EXPECT_NEAR((*in_m - *in_mm).norm(), 0, 1e-9);
  EXPECT_NEAR(mm.CenterInWorld().x(), 5000, 1e-9);
}

}  // namespace
}  // namespace mocap
