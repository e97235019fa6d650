// RefineWithMergedBlobs: a merged blob (the weighted mean of its members' projections) refines
// the markers it hides, triangulates a marker seen clean by one camera only, and is dropped when
// it does not hold what it was thought to. Four cameras 4 m around two markers 2 cm apart.
#include "server/reconstruction/merged_blobs.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "server/reconstruction/group_triangulation.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

constexpr double kSize_m2 = 4e-4;  // an apparent size: area x (depth / f)^2

class MergedBlobsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cameras_ = testing::FourCamerasAroundTheOrigin();
    for (const auto& camera : cameras_) pointers_.push_back(camera.get());
  }

  Eigen::Vector2d Pixel(int slot, const Eigen::Vector3d& x) const {
    return *pointers_[slot]->ProjectToPixel(x);
  }
  // The merged centroid as the model has it: members weighted by their area at their depth.
  Eigen::Vector2d MergedPixel(int slot, const std::vector<Eigen::Vector3d>& members) const {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double weights = 0;
    for (const auto& x : members) {
      const double depth = pointers_[slot]->PointInCam(x).z();
      const double w = kSize_m2 * std::pow(pointers_[slot]->intrinsics.fx / depth, 2);
      sum += w * Pixel(slot, x);
      weights += w;
    }
    return sum / weights;
  }
  // Views: marker m clean in `clean[m]` cameras (noise `noise_px`), both merged in `merged`.
  Group MakeGroup(const std::vector<std::vector<int>>& clean, const std::vector<int>& merged,
                  double noise_px, std::mt19937* rng) {
    std::normal_distribution<double> noise(0, noise_px);
    Group group;
    for (int slot = 0; slot < 4; ++slot) {
      View view;
      view.camera_slot = slot;
      for (int m = 0; m < 2; ++m) {
        if (std::find(clean[m].begin(), clean[m].end(), slot) == clean[m].end()) continue;
        const Eigen::Vector2d p =
            Pixel(slot, truth_[m]) + Eigen::Vector2d(noise(*rng), noise(*rng));
        view.frame.points.push_back({m, p.x(), p.y(), 6.0f});
      }
      group.views.push_back(view);
    }
    for (int slot : merged) {
      const Eigen::Vector2d p = MergedPixel(slot, truth_);
      group.views[slot].frame.points.push_back({protocol::kMerged, p.x(), p.y(), 10.0f});
      blobs_.push_back({slot, p, {0, 1}, {kSize_m2, kSize_m2}});
    }
    return group;
  }

  std::vector<std::unique_ptr<Camera>> cameras_;
  std::vector<const Camera*> pointers_;
  std::vector<Eigen::Vector3d> truth_ = {{0, 0, 1}, {0.02, 0.005, 1.01}};
  std::vector<MergedBlob> blobs_;
};

TEST_F(MergedBlobsTest, NoiseFreeBlobKeepsTheExactPositions) {
  std::mt19937 rng(1);
  const Group group = MakeGroup({{0, 1}, {0, 1}}, {2, 3}, 0, &rng);
  Frame3D frame = TriangulateGroup(group, pointers_, 2);
  ASSERT_TRUE(frame.markers[0].position_m && frame.markers[1].position_m);
  const std::vector<std::optional<Eigen::Vector3d>> prediction(2);
  EXPECT_EQ(RefineWithMergedBlobs(group, pointers_, blobs_, prediction, &frame), 0);
  for (int m = 0; m < 2; ++m) {
    EXPECT_LT((*frame.markers[m].position_m - truth_[m]).norm(), 1e-7) << m;
    EXPECT_EQ(frame.markers[m].camera_slots.size(), 4u) << m;  // 2 clean + 2 merged
  }
}

TEST_F(MergedBlobsTest, MarkerSeenCleanOnceIsTriangulatedWithTheBlobs) {
  std::mt19937 rng(2);
  // Marker 1 is clean in camera 0 only, merged with marker 0 in cameras 1 and 2.
  const Group group = MakeGroup({{0, 3}, {0}}, {1, 2}, 0, &rng);
  Frame3D frame = TriangulateGroup(group, pointers_, 2);
  ASSERT_FALSE(frame.markers[1].position_m);
  const std::vector<std::optional<Eigen::Vector3d>> prediction = {
      std::nullopt, truth_[1] + Eigen::Vector3d(0.004, -0.003, 0.002)};
  EXPECT_EQ(RefineWithMergedBlobs(group, pointers_, blobs_, prediction, &frame), 1);
  ASSERT_TRUE(frame.markers[1].position_m);
  EXPECT_LT((*frame.markers[1].position_m - truth_[1]).norm(), 1e-6);
}

// Marker 1 clean in camera 0 only, and 5 cm behind marker 0 on camera 1's ray, 0.5 px beside
// it there: inside its disc. Camera 1's blob would look much the same without marker 1 (hidden
// there, or dropped), so it cannot be marker 1's second view. The same blob with marker 1 a
// point without a disc (no size, no floor) places it (one blob of a 0.15 px model error leaves
// it loosely determined: that bound is widened too).
TEST_F(MergedBlobsTest, ABlobWhereAnotherMemberCoversTheMarkerCannotPlaceIt) {
  const Camera& camera1 = *pointers_[1];
  const Eigen::Vector3d ray = (truth_[0] - camera1.CenterInWorld()).normalized();
  const Eigen::Vector3d sideways = ray.cross(Eigen::Vector3d::UnitZ()).normalized();
  const double metres_per_px = (truth_[0] - camera1.CenterInWorld()).norm() / camera1.intrinsics.fx;
  truth_[1] = truth_[0] + 0.05 * ray + 0.5 * metres_per_px * sideways;
  ASSERT_NEAR((Pixel(1, truth_[1]) - Pixel(1, truth_[0])).norm(), 0.5, 0.05);
  std::mt19937 rng(6);
  const Group group = MakeGroup({{0, 2, 3}, {0}}, {1}, 0, &rng);
  const std::vector<std::optional<Eigen::Vector3d>> prediction = {
      std::nullopt, truth_[1] + Eigen::Vector3d(0.003, -0.002, 0.001)};
  Frame3D frame = TriangulateGroup(group, pointers_, 2);
  ASSERT_FALSE(frame.markers[1].position_m);
  EXPECT_EQ(RefineWithMergedBlobs(group, pointers_, blobs_, prediction, &frame), 0);
  EXPECT_FALSE(frame.markers[1].position_m);

  MergedBlobOptions points;
  points.hidden_px = 0;
  points.max_position_std_m_per_px = 1;
  for (MergedBlob& blob : blobs_) blob.size_m2 = {0, 0};
  EXPECT_EQ(RefineWithMergedBlobs(group, pointers_, blobs_, prediction, &frame, points), 1);
  ASSERT_TRUE(frame.markers[1].position_m);
  EXPECT_LT((*frame.markers[1].position_m - truth_[1]).norm(), 1e-3);
}

TEST_F(MergedBlobsTest, NoisyBlobsImproveOnTheCleanViewsAlone) {
  std::mt19937 rng(3);
  double plain_sq = 0, refined_sq = 0;
  for (int trial = 0; trial < 200; ++trial) {
    blobs_.clear();
    const Group group = MakeGroup({{0, 1}, {0, 1}}, {2, 3}, 0.2, &rng);
    // The blobs carry the same noise as clean views: the mean of two noisy centres.
    Group noisy = group;
    std::normal_distribution<double> noise(0, 0.2 / std::sqrt(2.0));
    for (size_t b = 0; b < blobs_.size(); ++b) {
      blobs_[b].pixel += Eigen::Vector2d(noise(rng), noise(rng));
      auto& point = noisy.views[blobs_[b].camera_slot].frame.points.back();
      point.x = blobs_[b].pixel.x();
      point.y = blobs_[b].pixel.y();
    }
    Frame3D frame = TriangulateGroup(noisy, pointers_, 2);
    ASSERT_TRUE(frame.markers[0].position_m && frame.markers[1].position_m);
    for (int m = 0; m < 2; ++m)
      plain_sq += (*frame.markers[m].position_m - truth_[m]).squaredNorm();
    RefineWithMergedBlobs(noisy, pointers_, blobs_, {std::nullopt, std::nullopt}, &frame);
    for (int m = 0; m < 2; ++m)
      refined_sq += (*frame.markers[m].position_m - truth_[m]).squaredNorm();
  }
  EXPECT_LT(refined_sq, 0.8 * plain_sq);
}

TEST_F(MergedBlobsTest, BlobThatDoesNotFitIsDropped) {
  std::mt19937 rng(4);
  Group group = MakeGroup({{0, 1, 2}, {0, 1, 2}}, {3}, 0, &rng);
  // Camera 3's blob holds a third marker too: its centroid is 1.5 px off.
  blobs_[0].pixel += Eigen::Vector2d(1.5, 0);
  Frame3D frame = TriangulateGroup(group, pointers_, 2);
  RefineWithMergedBlobs(group, pointers_, blobs_, {std::nullopt, std::nullopt}, &frame);
  for (int m = 0; m < 2; ++m) {
    EXPECT_LT((*frame.markers[m].position_m - truth_[m]).norm(), 1e-7) << m;
    const auto& slots = frame.markers[m].camera_slots;
    EXPECT_EQ(std::count(slots.begin(), slots.end(), 3), 0) << m;  // the clean views only
  }
}

TEST_F(MergedBlobsTest, UndeterminedClusterIsLeftAlone) {
  std::mt19937 rng(5);
  // Marker 1 only in one merged blob: not determined; nothing may change.
  const Group group = MakeGroup({{0, 2, 3}, {}}, {1}, 0, &rng);
  Frame3D frame = TriangulateGroup(group, pointers_, 2);
  const Eigen::Vector3d before = *frame.markers[0].position_m;
  EXPECT_EQ(RefineWithMergedBlobs(group, pointers_, blobs_, {std::nullopt, truth_[1]}, &frame), 0);
  EXPECT_FALSE(frame.markers[1].position_m);
  EXPECT_EQ(*frame.markers[0].position_m, before);
}

}  // namespace
}  // namespace mocap
