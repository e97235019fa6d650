#include "common/formats/bvh_writer.h"

#include <gtest/gtest.h>

#include <sstream>

#include "common/formats/bvh_reader.h"

namespace mocap {
namespace {

MarkerTake WalkTake(bool with_pelvis) {
  MarkerTake take;
  take.marker_names = {"LFHD", "C7", "LFWT", "RFWT", "LBWT", "RBWT"};
  if (!with_pelvis) take.marker_names[5] = "RKNE";
  take.frame_rate_hz = 120;
  take.units = LengthUnit::kMillimetre;
  for (int f = 0; f < 4; ++f) {
    std::vector<Eigen::Vector3d> row;
    for (int m = 0; m < 6; ++m) row.emplace_back(10.0 * f + m, 100.0 * m - f, 1000 + 3.0 * m * f);
    take.positions.push_back(row);
  }
  take.positions[2][1] = MarkerTake::Missing();
  return take;
}

BvhMotion Parse(const std::string& text) {
  std::istringstream in(text);
  StatusOr<BvhMotion> bvh = ReadBvh(in, "written.bvh");
  if (!bvh.ok()) {
    ADD_FAILURE() << bvh.error();
    return {};
  }
  return std::move(*bvh);
}

// BVH Y up back to the take's Z up.
Eigen::Vector3d FromBvh(double x, double y, double z) { return {x, -z, y}; }

TEST(BvhWriter, PelvisRootOneJointPerMarkerEveryFrame) {
  const MarkerTake take = WalkTake(true);
  std::ostringstream out;
  WriteBvh(out, take);
  const BvhMotion bvh = Parse(out.str());
  ASSERT_EQ(bvh.joints.size(), 7u);
  EXPECT_EQ(bvh.joints[0].name, "pelvis");
  for (int m = 0; m < 6; ++m) {
    EXPECT_EQ(bvh.joints[m + 1].name, take.marker_names[m]);
    EXPECT_EQ(bvh.joints[m + 1].parent, 0);
    EXPECT_TRUE(bvh.joints[m + 1].end_site.has_value());
  }
  EXPECT_NEAR(bvh.frame_time_s, 1.0 / 120, 1e-9);
  ASSERT_EQ(bvh.frame_count(), 4);
  for (int f = 0; f < 4; ++f) {
    ASSERT_EQ(bvh.frames[f].size(), 3u * 7);
    const std::vector<double>& r = bvh.frames[f];
    const Eigen::Vector3d root = FromBvh(r[0], r[1], r[2]);
    Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
    for (int m = 2; m < 6; ++m) pelvis += take.positions[f][m] / 4;
    EXPECT_LT((root - pelvis).norm(), 1e-5) << "frame " << f;
    for (int m = 0; m < 6; ++m) {
      const Eigen::Vector3d local = FromBvh(r[3 + 3 * m], r[4 + 3 * m], r[5 + 3 * m]);
      if (take.IsVisible(f, m)) {
        EXPECT_LT((root + local - take.positions[f][m]).norm(), 1e-5) << f << " " << m;
      } else {  // missing: at its rest offset, not at the root, not stale
        const Eigen::Vector3d& o = bvh.joints[m + 1].offset;
        EXPECT_LT((local - FromBvh(o.x(), o.y(), o.z())).norm(), 1e-5);
      }
    }
  }
}

TEST(BvhWriter, RestOffsetIsTheMeanLocalPosition) {
  const MarkerTake take = WalkTake(true);
  std::ostringstream out;
  WriteBvh(out, take);
  const BvhMotion bvh = Parse(out.str());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int f = 0; f < 4; ++f) {
    Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
    for (int m = 2; m < 6; ++m) pelvis += take.positions[f][m] / 4;
    mean += (take.positions[f][0] - pelvis) / 4;
  }
  const Eigen::Vector3d& o = bvh.joints[1].offset;
  EXPECT_LT((FromBvh(o.x(), o.y(), o.z()) - mean).norm(), 1e-5);
}

TEST(BvhWriter, ReferenceMarkerIsTheRoot) {
  const MarkerTake take = WalkTake(true);
  std::ostringstream out;
  WriteBvh(out, take, BvhOptions{1});
  const BvhMotion bvh = Parse(out.str());
  ASSERT_EQ(bvh.joints.size(), 6u);  // C7 is the root, not a joint
  EXPECT_EQ(bvh.joints[0].name, "C7");
  ASSERT_EQ(bvh.frame_count(), 4);
  const std::vector<double>& r = bvh.frames[0];
  EXPECT_LT((FromBvh(r[0], r[1], r[2]) - take.positions[0][1]).norm(), 1e-5);
}

TEST(BvhWriter, CentroidRootWithoutAllPelvisMarkers) {
  const MarkerTake take = WalkTake(false);
  EXPECT_EQ(ChooseBvhRoot(take, {}).name, "centroid");
  EXPECT_EQ(ChooseBvhRoot(take, {}).markers.size(), 6u);
  EXPECT_EQ(ChooseBvhRoot(WalkTake(true), {}).name, "pelvis");
}

}  // namespace
}  // namespace mocap
