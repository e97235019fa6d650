// BVH rotational skeleton (issue 9): the forward kinematics of the written file give back every
// tree bone's direction, frame by frame, on the CMU walk with the CMU 41-marker set's bones.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "common/formats/bvh_writer.h"
#include "common/formats/c3d_reader.h"
#include "common/formats/motion_analysis.h"
#include "tests/formats/bvh_fk.h"

namespace mocap {
namespace {

using testing::FkBone;
using testing::FkBvh;
using testing::ParseFkBvh;
using testing::RunFk;

Eigen::Vector3d ToBvh(const Eigen::Vector3d& p) { return {p.x(), p.z(), -p.y()}; }

double AngleRad(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

struct Walk {
  MarkerTake take;
  BvhOptions options;
};

Walk CmuWalk() {
  auto take = ReadC3dFile(MOCAP_SOURCE_DIR "/data/takes/07_01.c3d");
  auto set = ReadMarkerSetFile(MOCAP_SOURCE_DIR "/data/markersets/cmu41.yaml");
  EXPECT_TRUE(take.ok()) << take.error();
  EXPECT_TRUE(set.ok()) << set.error();
  Walk walk{*take, {}};
  walk.options.skeleton = BvhSkeleton::kRotational;
  walk.options.bones = BonesInTake(*set, *take);
  EXPECT_EQ(walk.options.bones.size(), set->bones.size());
  return walk;
}

// The measured bone of tree joint j in frame f (BVH coordinates), if its ends are seen.
std::optional<Eigen::Vector3d> Measured(const MarkerTake& take, const BvhTreeJoint& j, int f,
                                        const BvhRoot& root) {
  if (!take.IsVisible(f, j.marker)) return std::nullopt;
  Eigen::Vector3d head = Eigen::Vector3d::Zero();
  if (j.from_marker >= 0) {
    if (!take.IsVisible(f, j.from_marker)) return std::nullopt;
    head = take.positions[f][j.from_marker];
  } else {
    for (int m : root.markers) {
      if (!take.IsVisible(f, m)) return std::nullopt;
      head += take.positions[f][m] / static_cast<double>(root.markers.size());
    }
  }
  return ToBvh(take.positions[f][j.marker] - head);
}

TEST(BvhRotational, ForwardKinematicsGiveBackTheBoneDirectionsOnTheCmuWalk) {
  const Walk walk = CmuWalk();
  std::ostringstream out;
  WriteBvh(out, walk.take, walk.options);
  const FkBvh bvh = ParseFkBvh(out.str());
  const std::vector<BvhTreeJoint> tree = BuildBvhTree(walk.take, walk.options);
  const BvhRoot root = ChooseBvhRoot(walk.take, walk.options);
  ASSERT_EQ(root.name, "pelvis");
  ASSERT_EQ(bvh.joints.size(), tree.size() + 1);
  ASSERT_EQ(tree.size(), static_cast<size_t>(walk.take.marker_count()));  // one bone per marker
  EXPECT_EQ(bvh.joints[0].name, "pelvis");
  EXPECT_EQ(bvh.joints[0].channels.size(), 6u);
  for (size_t j = 0; j < tree.size(); ++j) {
    EXPECT_EQ(bvh.joints[j + 1].name, walk.take.marker_names[tree[j].marker]);
    EXPECT_EQ(bvh.joints[j + 1].parent, tree[j].parent + 1);
    EXPECT_EQ(bvh.joints[j + 1].channels,
              (std::vector<BvhChannel>{BvhChannel::kZrotation, BvhChannel::kXrotation,
                                       BvhChannel::kYrotation}));
  }
  ASSERT_EQ(bvh.frame_count(), walk.take.frame_count());
  EXPECT_NEAR(bvh.frame_time_s, 1.0 / walk.take.frame_rate_hz, 1e-9);

  double worst_rad = 0;
  int checked = 0;
  for (int f = 0; f < walk.take.frame_count(); ++f) {
    const testing::FkPose pose = RunFk(bvh, f);
    for (size_t j = 0; j < tree.size(); ++j) {
      const auto measured = Measured(walk.take, tree[j], f, root);
      if (!measured) continue;
      const double error = AngleRad(FkBone(bvh, pose, static_cast<int>(j) + 1), *measured);
      worst_rad = std::max(worst_rad, error);
      ++checked;
      ASSERT_LT(error, 1e-3) << "frame " << f << " joint " << bvh.joints[j + 1].name;
    }
  }
  std::cout << "bone directions: " << checked << " checked, worst " << worst_rad << " rad\n";
  EXPECT_GT(checked, 40 * walk.take.frame_count() * 9 / 10);
}

TEST(BvhRotational, OffsetsAreMedianBoneLengths) {
  const Walk walk = CmuWalk();
  std::ostringstream out;
  WriteBvh(out, walk.take, walk.options);
  const FkBvh bvh = ParseFkBvh(out.str());
  const std::vector<BvhTreeJoint> tree = BuildBvhTree(walk.take, walk.options);
  const BvhRoot root = ChooseBvhRoot(walk.take, walk.options);
  for (size_t j = 0; j < tree.size(); ++j) {
    std::vector<double> lengths;
    for (int f = 0; f < walk.take.frame_count(); ++f) {
      if (auto m = Measured(walk.take, tree[j], f, root)) lengths.push_back(m->norm());
    }
    ASSERT_FALSE(lengths.empty());
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    const BvhJoint& joint = bvh.joints[j + 1];
    const Eigen::Vector3d rest = testing::RestBone(bvh, static_cast<int>(j) + 1);
    EXPECT_NEAR(rest.norm(), lengths[lengths.size() / 2], 1e-4) << joint.name;
    if (tree[j].parent < 0) {
      EXPECT_EQ(joint.offset.norm(), 0) << joint.name;
    }
  }
}

TEST(BvhRotational, AMissingMarkerHoldsThePreviousRotation) {
  Walk walk = CmuWalk();
  const auto lkne = std::find(walk.take.marker_names.begin(), walk.take.marker_names.end(), "LKNE");
  ASSERT_NE(lkne, walk.take.marker_names.end());
  const int m = static_cast<int>(lkne - walk.take.marker_names.begin());
  for (int f = 100; f < 110; ++f) walk.take.positions[f][m] = MarkerTake::Missing();
  std::ostringstream out;
  WriteBvh(out, walk.take, walk.options);
  const FkBvh bvh = ParseFkBvh(out.str());
  const std::vector<BvhTreeJoint> tree = BuildBvhTree(walk.take, walk.options);
  const auto it =
      std::find_if(tree.begin(), tree.end(), [&](const BvhTreeJoint& j) { return j.marker == m; });
  ASSERT_NE(it, tree.end());
  const int joint = static_cast<int>(it - tree.begin()) + 1;
  const Eigen::Vector3d before = FkBone(bvh, RunFk(bvh, 99), joint);
  for (int f = 100; f < 110; ++f) {
    EXPECT_LT(AngleRad(FkBone(bvh, RunFk(bvh, f), joint), before), 1e-6) << "frame " << f;
  }
  EXPECT_GT(AngleRad(FkBone(bvh, RunFk(bvh, 110), joint), before), 1e-3);  // it moves again
}

TEST(BvhRotational, ReferenceMarkerIsTheRootAndBonesLeaveIt) {
  MarkerTake take;
  take.marker_names = {"A", "B", "C", "D"};
  take.frame_rate_hz = 100;
  for (int f = 0; f < 3; ++f) {
    take.positions.push_back({{0, 0, 0}, {100, 0, 10.0 * f}, {100, 100, 0}, {0, 0, 50}});
  }
  BvhOptions options;
  options.reference_marker = 0;
  options.skeleton = BvhSkeleton::kRotational;
  options.bones = {{0, 1}, {1, 2}, {2, 0}};  // a loop: C-A closes it; D has no bone
  const std::vector<BvhTreeJoint> tree = BuildBvhTree(take, options);
  ASSERT_EQ(tree.size(), 3u);  // B, C (from A), D (from the root point)
  std::ostringstream out;
  WriteBvh(out, take, options);
  const FkBvh bvh = ParseFkBvh(out.str());
  ASSERT_EQ(bvh.joints.size(), 4u);
  EXPECT_EQ(bvh.joints[0].name, "A");
  std::vector<std::string> names;
  for (const auto& j : bvh.joints) names.push_back(j.name);
  EXPECT_EQ(names, (std::vector<std::string>{"A", "B", "C", "D"}));
  for (int f = 0; f < 3; ++f) {
    const testing::FkPose pose = RunFk(bvh, f);
    for (size_t j = 0; j < tree.size(); ++j) {
      const Eigen::Vector3d head =
          tree[j].from_marker < 0 ? take.positions[f][0] : take.positions[f][tree[j].from_marker];
      const Eigen::Vector3d measured = ToBvh(take.positions[f][tree[j].marker] - head);
      EXPECT_LT(AngleRad(FkBone(bvh, pose, static_cast<int>(j) + 1), measured), 1e-6);
    }
  }
}

TEST(BvhRotational, ParsesTheSkeletonName) {
  EXPECT_EQ(ParseBvhSkeleton("markers"), BvhSkeleton::kMarkers);
  EXPECT_EQ(ParseBvhSkeleton("rotational"), BvhSkeleton::kRotational);
  EXPECT_FALSE(ParseBvhSkeleton("bones").has_value());
}

}  // namespace
}  // namespace mocap
