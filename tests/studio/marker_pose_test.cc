// A marker set's pose from a frame of the real CMU walk (data/takes/07_01.c3d, credits in
// data/takes/SOURCES.md).
#include "studio/marker_pose.h"

#include <gtest/gtest.h>

#include "common/formats/take_reader.h"
#include "common/synth/synthetic_view.h"

namespace mocap::studio {
namespace {

class MarkerPoseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto take = ReadTakeFile(MOCAP_SOURCE_DIR "/data/takes/07_01.c3d");
    ASSERT_TRUE(take) << take.error();
    walk_ = TakeToWorldMetres(*take);
    auto set = ReadMarkerSetFile(MOCAP_SOURCE_DIR "/data/markersets/cmu41.yaml");
    ASSERT_TRUE(set) << set.error();
    set_ = *set;
  }
  MarkerTake walk_;
  MarkerSet set_;
};

TEST_F(MarkerPoseTest, TheLastFrameGivesEveryMarkerWhereTheTakeHasIt) {
  const auto posed = WithPoseFromTake(set_, walk_, -1);
  ASSERT_TRUE(posed) << posed.error();
  ASSERT_EQ(posed->pose_m.size(), 41u);
  const int last = walk_.frame_count() - 1;
  for (int t = 0; t < walk_.marker_count(); ++t) {
    const int m = set_.IndexOf(walk_.marker_names[t]);
    ASSERT_GE(m, 0) << walk_.marker_names[t];
    ASSERT_TRUE(posed->pose_m[m]) << walk_.marker_names[t];
    EXPECT_EQ(*posed->pose_m[m], walk_.positions[last][t]);
  }
  // A foot's bones as the labeller will read them (LHEE-LTOE about 22 cm in this walk).
  const double heel_toe_m = *posed->PoseDistanceM(set_.IndexOf("LHEE"), set_.IndexOf("LTOE"));
  EXPECT_GT(heel_toe_m, 0.18);
  EXPECT_LT(heel_toe_m, 0.26);
}

TEST_F(MarkerPoseTest, AHiddenMarkerIsLeftOutOfThePose) {
  walk_.positions[0][3] = MarkerTake::Missing();
  const auto posed = WithPoseFromTake(set_, walk_, 0);
  ASSERT_TRUE(posed) << posed.error();
  EXPECT_FALSE(posed->pose_m[set_.IndexOf(walk_.marker_names[3])]);
}

TEST_F(MarkerPoseTest, AFrameOutsideTheTakeIsNamed) {
  for (const int frame : {316, -317}) {
    const auto posed = WithPoseFromTake(set_, walk_, frame);
    ASSERT_FALSE(posed);
    EXPECT_NE(posed.error().find("frame " + std::to_string(frame)), std::string::npos);
    EXPECT_NE(posed.error().find("316 frames"), std::string::npos);
  }
}

TEST_F(MarkerPoseTest, AFrameWithoutTwoMarkersIsNoPose) {
  for (auto& at : walk_.positions[5]) at = MarkerTake::Missing();
  const auto posed = WithPoseFromTake(set_, walk_, 5);
  ASSERT_FALSE(posed);
  EXPECT_NE(posed.error().find("frame 5: 0 of the marker set's markers"), std::string::npos);
}

}  // namespace
}  // namespace mocap::studio
