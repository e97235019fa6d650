// The synthetic studio's fault injection (synth:...&wrong=P): which labelled points are replaced,
// how far they move, and that every draw is a pure function of (seed, frame, label).
#include <gtest/gtest.h>

#include <cmath>

#include "client/source/synthetic_source.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

constexpr int kWidth = 640, kHeight = 480;

// 41 labelled points in the middle of the image, then one unlabelled and one merged blob.
std::vector<protocol::Point2D> FramePoints() {
  std::vector<protocol::Point2D> points;
  for (int m = 0; m < 41; ++m) points.push_back({m, 200.0 + 5 * m, 240.0 - 2 * m, 4.5f});
  points.push_back({protocol::kUnlabeled, 100, 100, 4});
  points.push_back({protocol::kMerged, 500, 400, 9});
  return points;
}

WrongPointOptions Wrong(double probability, uint64_t seed = 7) {
  WrongPointOptions options;
  options.probability = probability;
  options.seed = seed;
  return options;
}

TEST(InjectWrongPoints, ReplacesTheGivenFractionOfLabelledPointsOnly) {
  const std::vector<protocol::Point2D> original = FramePoints();
  int labelled = 0, replaced = 0, counted = 0;
  for (uint64_t frame = 0; frame < 2000; ++frame) {
    std::vector<protocol::Point2D> points = original;
    counted += InjectWrongPoints(Wrong(0.05), frame, kWidth, kHeight, &points);
    ASSERT_EQ(points.size(), original.size());
    for (size_t i = 0; i < points.size(); ++i) {
      EXPECT_EQ(points[i].marker_index, original[i].marker_index);  // the label is kept
      EXPECT_EQ(points[i].area_px, original[i].area_px);
      const bool moved = points[i].x != original[i].x || points[i].y != original[i].y;
      if (original[i].marker_index < 0) {
        EXPECT_FALSE(moved) << "an unlabelled or merged blob was moved";
        continue;
      }
      ++labelled;
      replaced += moved;
    }
  }
  EXPECT_EQ(counted, replaced);
  // 82000 draws of p = 0.05: sd 0.00076, so +-0.003 is 4 sd.
  EXPECT_NEAR(static_cast<double>(replaced) / labelled, 0.05, 0.003);
}

TEST(InjectWrongPoints, DistanceIsUniformBetween3And30PxInEveryDirection) {
  const std::vector<protocol::Point2D> original = FramePoints();
  std::vector<double> distances;
  Eigen::Vector2d mean_direction = Eigen::Vector2d::Zero();
  for (uint64_t frame = 0; frame < 500; ++frame) {
    std::vector<protocol::Point2D> points = original;
    InjectWrongPoints(Wrong(1.0), frame, kWidth, kHeight, &points);
    for (int m = 0; m < 41; ++m) {
      const Eigen::Vector2d offset(points[m].x - original[m].x, points[m].y - original[m].y);
      distances.push_back(offset.norm());
      mean_direction += offset.normalized();
    }
  }
  int below_middle = 0;
  for (double d : distances) {
    EXPECT_GE(d, 3.0 - 1e-9);
    EXPECT_LE(d, 30.0 + 1e-9);
    below_middle += d < 16.5;
  }
  const double n = static_cast<double>(distances.size());
  EXPECT_NEAR(below_middle / n, 0.5, 0.02);      // uniform: half below the middle
  EXPECT_LT((mean_direction / n).norm(), 0.03);  // no preferred direction
}

TEST(InjectWrongPoints, DeterministicPerSeedFrameAndLabel) {
  std::vector<protocol::Point2D> a = FramePoints(), b = FramePoints(), c = FramePoints();
  InjectWrongPoints(Wrong(0.3, 7), 12, kWidth, kHeight, &a);
  InjectWrongPoints(Wrong(0.3, 7), 12, kWidth, kHeight, &b);
  InjectWrongPoints(Wrong(0.3, 8), 12, kWidth, kHeight, &c);
  int differ_by_seed = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x);
    EXPECT_EQ(a[i].y, b[i].y);
    differ_by_seed += a[i].x != c[i].x;
  }
  EXPECT_GT(differ_by_seed, 0);
  // The draw belongs to the label, not to the point's place in the frame.
  const std::vector<protocol::Point2D> in_order = FramePoints();
  std::vector<protocol::Point2D> reversed(in_order.rbegin(), in_order.rend());
  InjectWrongPoints(Wrong(0.3, 7), 12, kWidth, kHeight, &reversed);
  for (const protocol::Point2D& p : reversed) {
    if (p.marker_index < 0) continue;
    EXPECT_EQ(p.x, a[p.marker_index].x);
    EXPECT_EQ(p.y, a[p.marker_index].y);
  }
}

TEST(InjectWrongPoints, StaysInsideTheImage) {
  for (uint64_t frame = 0; frame < 200; ++frame) {
    std::vector<protocol::Point2D> points{{0, 1, 1, 4}, {1, 638, 240, 4}, {2, 320, 478.5, 4}};
    InjectWrongPoints(Wrong(1.0), frame, kWidth, kHeight, &points);
    for (const protocol::Point2D& p : points) {
      EXPECT_GE(p.x, 0);
      EXPECT_LE(p.x, kWidth - 1);
      EXPECT_GE(p.y, 0);
      EXPECT_LE(p.y, kHeight - 1);
    }
    // Off an edge (not a corner) it goes the other way: the distance is kept.
    const double d = std::hypot(points[1].x - 638, points[1].y - 240);
    EXPECT_GE(d, 3.0 - 1e-9);
    EXPECT_LE(d, 30.0 + 1e-9);
  }
}

TEST(InjectWrongPoints, ZeroProbabilityChangesNothing) {
  std::vector<protocol::Point2D> points = FramePoints();
  EXPECT_EQ(InjectWrongPoints(Wrong(0), 3, kWidth, kHeight, &points), 0);
  for (size_t i = 0; i < points.size(); ++i) EXPECT_EQ(points[i].x, FramePoints()[i].x);
}

// Through the source: the URI's wrong= and seed=, the count, the summary, the unchanged image.
TEST(SyntheticSourceFaults, UriWrongKeyInjectsAndCounts) {
  const Camera camera = testing::LookAtCamera({0.3, -5.5, 1.2}, {0.3, 0.6, 0.9}, 500, Distortion{});
  const std::string take = MOCAP_SOURCE_DIR "/data/takes/07_01.c3d";
  auto uri = ParseSourceUri("synth:" + take + "?wrong=0.5&seed=3&frames=2");
  ASSERT_TRUE(uri.ok()) << uri.error();
  auto source = SyntheticSource::Open(*uri, camera);
  ASSERT_TRUE(source.ok()) << source.error();
  EXPECT_EQ((*source)->options().wrong.probability, 0.5);
  EXPECT_EQ((*source)->options().wrong.seed, 3u);
  auto clean_uri = ParseSourceUri("synth:" + take + "?seed=3&frames=2");
  auto clean = SyntheticSource::Open(*clean_uri, camera);
  ASSERT_TRUE(clean.ok());
  EXPECT_EQ((*clean)->FaultSummary(), "");

  Frame frame, clean_frame;
  ASSERT_EQ((*source)->Read(&frame, nullptr), ReadResult::kFrame);
  ASSERT_EQ((*clean)->Read(&clean_frame, nullptr), ReadResult::kFrame);
  EXPECT_EQ(cv::norm(frame.image, clean_frame.image, cv::NORM_INF), 0);  // the renderer is not

  protocol::Frame2D frame_2d;
  frame_2d.sequence = frame.sequence;
  frame_2d.points = FramePoints();
  std::vector<protocol::Point2D> expected = FramePoints();
  const int injected = InjectWrongPoints((*source)->options().wrong, frame.sequence,
                                         camera.image_width, camera.image_height, &expected);
  (*source)->InjectFaults(&frame_2d);
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(frame_2d.points[i].x, expected[i].x);
  EXPECT_GT(injected, 0);
  EXPECT_EQ((*source)->FaultSummary(), "wrong=0.5: " + std::to_string(injected) +
                                           " of 41 labelled points replaced (3-30 px off)");
  auto bad = ParseSourceUri("synth:" + take + "?wrong=1.5");
  EXPECT_FALSE(SyntheticSource::Open(*bad, camera).ok());
}

}  // namespace
}  // namespace mocap
