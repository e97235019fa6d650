#include "common/geometry/robust_triangulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

std::vector<Camera> Ring(int n) {
  std::vector<Camera> cams;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    cams.push_back(testing::LookAtCamera({6 * std::cos(a), 6 * std::sin(a), 2.0}, {0, 0, 1}, 500,
                                         {-0.1, 0.01, 0, 0, 0}));
  }
  return cams;
}

std::vector<Observation> Observe(const std::vector<Camera>& cams, const Eigen::Vector3d& p) {
  std::vector<Observation> obs;
  for (const Camera& c : cams) obs.push_back({&c, *c.ProjectToPixel(p)});
  return obs;
}

TEST(TriangulateRobust, CleanViewsAllInliers) {
  const auto cams = Ring(5);
  const Eigen::Vector3d p(0.3, -0.2, 1.2);
  const auto result = TriangulateRobust(Observe(cams, p));
  ASSERT_TRUE(result);
  EXPECT_EQ(result->inliers.size(), 5u);
  EXPECT_LT((result->point.point_in_world - p).norm(), 1e-9);
}

TEST(TriangulateRobust, RejectsOneWrongView) {
  const auto cams = Ring(5);
  const Eigen::Vector3d p(0.3, -0.2, 1.2);
  auto obs = Observe(cams, p);
  obs[2].pixel += Eigen::Vector2d(15, -9);  // a mislabelled blob
  const auto plain = TriangulateDlt(obs);
  ASSERT_TRUE(plain);
  EXPECT_GT((plain->point_in_world - p).norm(), 0.01);  // DLT is pulled away by centimetres
  const auto result = TriangulateRobust(obs);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->inliers, (std::vector<int>{0, 1, 3, 4}));
  EXPECT_LT((result->point.point_in_world - p).norm(), 1e-9);
}

// Four views 0.3-1.6 px off (merged and noisy blobs): the inliers' least-squares point leaves one
// beyond the 1 px bound. That view goes, not the marker (which came out missing before: the
// CMU walk's C7 at frame 0 of an auto-labelled take, then named on RBHD's blobs for 38 frames).
TEST(TriangulateRobust, AViewTheFitLeavesBeyondTheBoundGoesNotTheMarker) {
  const auto cams = Ring(4);
  const Eigen::Vector3d p(0.3, -0.2, 1.2);
  auto obs = Observe(cams, p);
  const Eigen::Vector2d off_px[] = {{-0.5, -0.3}, {1.2, 1.1}, {0.6, 0.4}, {0.3, 0.1}};
  for (int i = 0; i < 4; ++i) obs[i].pixel += off_px[i];
  RobustTriangulationOptions options;
  options.inlier_threshold_px = 1.0;
  const auto result = TriangulateRobust(obs, options);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->inliers, (std::vector<int>{0, 2, 3}));
  for (double e : result->point.reprojection_error_px) EXPECT_LE(e, 1.0);
  EXPECT_LT((result->point.point_in_world - p).norm(), 0.01);
}

TEST(TriangulateRobust, TwoDisagreeingViewsAreMissingNotGarbage) {
  const auto cams = Ring(2);
  auto obs = Observe(cams, {0, 0, 1});
  obs[1].pixel.x() += 20;
  EXPECT_FALSE(TriangulateRobust(obs));
}

TEST(TriangulateRobust, RefinementBeatsLinearDltUnderNoise) {
  const auto cams = Ring(5);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.5);
  double dlt_sq = 0, refined_sq = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d p(0.5 * std::sin(k), 0.5 * std::cos(3 * k), 1 + 0.5 * std::sin(7 * k));
    auto obs = Observe(cams, p);
    for (auto& o : obs) o.pixel += Eigen::Vector2d(noise(rng), noise(rng));
    const auto dlt = TriangulateDlt(obs);
    const auto robust = TriangulateRobust(obs);
    ASSERT_TRUE(dlt && robust);
    dlt_sq += (dlt->point_in_world - p).squaredNorm();
    refined_sq += (robust->point.point_in_world - p).squaredNorm();
  }
  EXPECT_LE(refined_sq, dlt_sq);
}

TEST(RefineReprojection, ConvergesFromAnOffsetStart) {
  const auto cams = Ring(4);
  const Eigen::Vector3d p(0.1, 0.2, 0.9);
  const Eigen::Vector3d refined =
      RefineReprojection(Observe(cams, p), p + Eigen::Vector3d(0.02, -0.01, 0.03));
  EXPECT_LT((refined - p).norm(), 1e-7);
}

}  // namespace
}  // namespace mocap
