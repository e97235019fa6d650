// PairTriangulations: the epipolar test before the DLT never changes which pairs are accepted,
// and each pair is triangulated at most once.
#include "server/reconstruction/pair_triangulations.h"

#include <gtest/gtest.h>

#include <random>

#include "common/geometry/triangulation.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

constexpr double kMaxRmsPx = 1.0;

protocol::Point2D PointAt(const Eigen::Vector2d& px) { return {-1, px.x(), px.y(), 10.f}; }

TEST(PairTriangulations, AcceptsExactlyThePairsTheDltAccepts) {
  Distortion barrel;
  barrel.k1 = -0.25;
  barrel.k2 = 0.08;
  for (const Distortion& distortion : {Distortion{}, barrel}) {
    const Camera a = testing::LookAtCamera({4, 0, 2}, {0, 0, 1}, 500, distortion);
    const Camera b = testing::LookAtCamera({0, 4, 2}, {0, 0, 1}, 450, distortion);
    // Points of one marker seen with growing pixel noise: some pairs pass, some do not.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> box(-0.6, 0.6);
    std::normal_distribution<double> noise(0, 1.2);
    std::vector<protocol::Point2D> in_a, in_b;
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector3d x(box(rng), box(rng), 1 + box(rng));
      const Eigen::Vector2d n(noise(rng), noise(rng));
      in_a.push_back(PointAt(*a.ProjectToPixel(x) + n));
      in_b.push_back(PointAt(*b.ProjectToPixel(x) - n));
    }
    PairTriangulations pairs({{&a, &in_a}, {&b, &in_b}}, kMaxRmsPx);
    int accepted = 0, rejected = 0;
    for (size_t i = 0; i < in_a.size(); ++i) {
      const auto dlt = TriangulateDlt({{&a, {in_a[i].x, in_a[i].y}}, {&b, {in_b[i].x, in_b[i].y}}});
      const bool dlt_accepts = dlt && dlt->rms_reprojection_error_px <= kMaxRmsPx;
      const auto got = pairs.Get(0, static_cast<int>(i), 1, static_cast<int>(i));
      ASSERT_EQ(got.has_value(), dlt_accepts)
          << "pair " << i << " rms " << dlt->rms_reprojection_error_px;
      if (got) {
        EXPECT_LT((*got - dlt->point_in_world).norm(), 1e-9);
        ++accepted;
      } else {
        ++rejected;
      }
    }
    EXPECT_GT(accepted, 50);  // both outcomes are exercised
    EXPECT_GT(rejected, 50);
    EXPECT_LT(pairs.dlt_count(), in_a.size());  // some were rejected without a DLT
  }
}

TEST(PairTriangulations, RejectsTwoDifferentMarkersWithoutADlt) {
  const Camera a = testing::LookAtCamera({4, 0, 2}, {0, 0, 1});
  const Camera b = testing::LookAtCamera({0, 4, 2}, {0, 0, 1});
  const std::vector<protocol::Point2D> in_a{PointAt(*a.ProjectToPixel({0, 0, 1}))};
  const std::vector<protocol::Point2D> in_b{PointAt(*b.ProjectToPixel({0.1, 0, 1.3}))};
  PairTriangulations pairs({{&a, &in_a}, {&b, &in_b}}, kMaxRmsPx);
  EXPECT_FALSE(pairs.Get(0, 0, 1, 0).has_value());
  EXPECT_EQ(pairs.dlt_count(), 0u);
}

TEST(PairTriangulations, TriangulatesEachPairOnceInEitherOrder) {
  const Camera a = testing::LookAtCamera({4, 0, 2}, {0, 0, 1});
  const Camera b = testing::LookAtCamera({0, 4, 2}, {0, 0, 1});
  const Eigen::Vector3d x(0.1, -0.2, 1.1);
  const std::vector<protocol::Point2D> in_a{PointAt(*a.ProjectToPixel(x))};
  const std::vector<protocol::Point2D> in_b{PointAt(*b.ProjectToPixel(x))};
  PairTriangulations pairs({{&a, &in_a}, {&b, &in_b}}, kMaxRmsPx);
  const auto ab = pairs.Get(0, 0, 1, 0);
  const auto ba = pairs.Get(1, 0, 0, 0);
  ASSERT_TRUE(ab && ba);
  EXPECT_LT((*ab - x).norm(), 1e-9);
  EXPECT_EQ(*ab, *ba);
  EXPECT_EQ(pairs.dlt_count(), 1u);
}

}  // namespace
}  // namespace mocap
