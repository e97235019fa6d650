#include "common/geometry/triangulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

using testing::LookAtCamera;

std::vector<Camera> Ring(int n, double radius, Distortion distortion = {}) {
  std::vector<Camera> cams;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    cams.push_back(LookAtCamera({radius * std::cos(a), radius * std::sin(a), 2.0}, {0, 0, 1}, 500,
                                distortion));
  }
  return cams;
}

std::vector<Observation> Observe(const std::vector<Camera>& cams, const Eigen::Vector3d& p) {
  std::vector<Observation> obs;
  for (const Camera& c : cams) {
    const auto pixel = c.ProjectToPixel(p);
    if (pixel) obs.push_back({&c, *pixel});
  }
  return obs;
}

TEST(TriangulateDlt, RecoversPointsFromManyViews) {
  const Distortion lens{-0.2, 0.05, 0.001, -0.001, 0.0};
  for (int n : {2, 3, 5, 8}) {
    const std::vector<Camera> cams = Ring(n, 6.0, lens);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3d p(u(rng), u(rng), 1.0 + u(rng));
      const auto result = TriangulateDlt(Observe(cams, p));
      ASSERT_TRUE(result) << n << " views";
      EXPECT_LE((result->point_in_world - p).norm() / p.norm(), 1e-9) << n << " views";
      for (double e : result->reprojection_error_px) EXPECT_LT(e, 1e-6);
    }
  }
}

TEST(TriangulateDlt, ReportsPerViewReprojectionError) {
  const std::vector<Camera> cams = Ring(4, 6.0);
  const Eigen::Vector3d p(0.2, 0.1, 1.1);
  std::vector<Observation> obs = Observe(cams, p);
  obs[1].pixel.x() += 2.0;
  const auto result = TriangulateDlt(obs);
  ASSERT_TRUE(result);
  ASSERT_EQ(result->reprojection_error_px.size(), 4u);
  EXPECT_GT(result->reprojection_error_px[1], 0.5);
  EXPECT_GT(result->rms_reprojection_error_px, 0.2);
}

TEST(RayAngles, SpanTestAgreesWithTheLargestAngle) {
  // Camera pairs 0.5-3 degrees apart as seen from the point, around the 1 degree threshold.
  const Eigen::Vector3d p(0, 0, 1);
  for (double deg : {0.5, 0.9, 0.99, 1.01, 1.1, 3.0}) {
    const double a = deg * M_PI / 180.0;
    const Camera c0 = LookAtCamera({6, 0, 1}, p);
    const Camera c1 = LookAtCamera({6 * std::cos(a), 6 * std::sin(a), 1}, p);
    const Camera c2 = LookAtCamera({6 * std::cos(a / 2), 6 * std::sin(a / 2), 1}, p);
    const std::vector<const Camera*> cams = {&c0, &c2, &c1};
    EXPECT_NEAR(MaxRayAngleDeg(cams, p), deg, 1e-9);
    EXPECT_EQ(RaysSpanAtLeastDeg(cams, p, 1.0), deg >= 1.0) << deg;
    EXPECT_EQ(RaysSpanAtLeastDeg({&c0, &c2}, p, 1.0), deg / 2 >= 1.0) << deg;
    EXPECT_TRUE(RaysSpanAtLeastDeg(cams, p, 0.0));
  }
}

TEST(TriangulateDltDegenerate, FewerThanTwoViews) {
  const std::vector<Camera> cams = Ring(3, 6.0);
  const auto obs = Observe(cams, {0, 0, 1});
  EXPECT_FALSE(TriangulateDlt({}));
  EXPECT_FALSE(TriangulateDlt({obs[0]}));
}

TEST(TriangulateDltDegenerate, ParallelRays) {
  // Two cameras 1 mm apart looking at a point 6 m away: the rays are almost parallel.
  const Camera a = LookAtCamera({6, 0, 1}, {0, 0, 1});
  const Camera b = LookAtCamera({6, 0.001, 1}, {0, 0, 1});
  const Eigen::Vector3d p(0, 0, 1);
  EXPECT_FALSE(TriangulateDlt({{&a, *a.ProjectToPixel(p)}, {&b, *b.ProjectToPixel(p)}}));
  // The same camera twice.
  EXPECT_FALSE(TriangulateDlt({{&a, *a.ProjectToPixel(p)}, {&a, *a.ProjectToPixel(p)}}));
}

TEST(TriangulateDltDegenerate, SolutionBehindCamera) {
  // Two cameras facing each other; pixels chosen so that the rays meet behind camera a.
  const Camera a = LookAtCamera({3, 0, 1}, {0, 0, 1});
  const Camera b = LookAtCamera({0, 3, 1}, {0, 0, 1});
  const Eigen::Vector3d behind_a(6, -1, 1);  // in front of b, behind a
  const Eigen::Vector3d h = a.ProjectionMatrix() * behind_a.homogeneous();
  const Eigen::Vector2d pixel_a = h.hnormalized();  // the image of the mirrored ray
  const auto pixel_b = b.ProjectToPixel(behind_a);
  ASSERT_TRUE(pixel_b);
  EXPECT_FALSE(TriangulateDlt({{&a, pixel_a}, {&b, *pixel_b}}));
}

TEST(TriangulateDltDegenerate, NanPixel) {
  const std::vector<Camera> cams = Ring(3, 6.0);
  auto obs = Observe(cams, {0, 0, 1});
  obs[2].pixel.y() = std::nan("");
  EXPECT_FALSE(TriangulateDlt(obs));
  obs[2].pixel.y() = INFINITY;
  EXPECT_FALSE(TriangulateDlt(obs));
}

TEST(TriangulateDltDegenerate, NullCamera) {
  const std::vector<Camera> cams = Ring(2, 6.0);
  auto obs = Observe(cams, {0, 0, 1});
  obs[0].camera = nullptr;
  EXPECT_FALSE(TriangulateDlt(obs));
}

}  // namespace
}  // namespace mocap
