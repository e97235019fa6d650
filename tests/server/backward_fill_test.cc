// The forward result's gaps filled from the backward pass only with the track segments that
// join the forward result (server/export/backward_fill.h).
#include "server/export/backward_fill.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/formats/marker_take.h"

namespace mocap {
namespace {

const Eigen::Vector3d kMissing = MarkerTake::Missing();

// The samples filled or replaced; -1 on an error.
int Taken(const StatusOr<BackwardFillCounts>& counts) {
  return counts.ok() ? counts->filled + counts->replaced : -1;
}

// Two markers, 8 groups: marker 0 moves 1 cm per group along x, marker 1 stays 0.5 m away.
Eigen::Vector3d At(size_t m, size_t g) {
  return Eigen::Vector3d(0.01 * static_cast<double>(g), 0.5 * static_cast<double>(m), 1);
}
PassRows Full(size_t groups = 8) {
  PassRows rows(groups);
  for (size_t g = 0; g < groups; ++g) rows[g] = {At(0, g), At(1, g)};
  return rows;
}
// The backward pass measured every marker everywhere (0.1 px), each in one segment (m + 1).
BackwardPassRows Backward(size_t groups = 8) {
  BackwardPassRows b{Full(groups), {}, {}};
  for (size_t g = 0; g < groups; ++g) {
    b.rms_px.push_back({0.1f, 0.1f});
    b.segment.push_back({1, 2});
  }
  return b;
}
PassRows WithGap(size_t from, size_t to, size_t m = 0) {
  PassRows forward = Full();
  for (size_t g = from; g < to; ++g) forward[g][m] = kMissing;
  return forward;
}

TEST(BackwardFill, AJoinedSegmentFillsTheGap) {
  PassRows forward = WithGap(2, 5);
  std::vector<std::vector<bool>> taken;
  auto count = FillFromBackwardPass(&forward, {}, Backward(), &taken);
  ASSERT_TRUE(count.ok()) << count.error();
  EXPECT_EQ(count->filled, 3);
  EXPECT_EQ(count->replaced, 0);
  for (size_t g = 0; g < 8; ++g) {
    EXPECT_EQ(taken[g][0], g >= 2 && g < 5) << g;
    EXPECT_FALSE(taken[g][1]);
    EXPECT_EQ(forward[g][0], At(0, g)) << g;
  }
}

TEST(BackwardFill, TheTakesEndsAndCoastingAreFilledToo) {
  std::vector<std::vector<bool>> taken;
  PassRows start = WithGap(0, 4, 1);
  EXPECT_EQ(Taken(FillFromBackwardPass(&start, {}, Backward(), &taken)), 4);
  PassRows end = WithGap(5, 8);
  EXPECT_EQ(Taken(FillFromBackwardPass(&end, {}, Backward(), &taken)), 3);
  // The backward track coasted through group 3 (not measured there, the same segment).
  BackwardPassRows coasting = Backward();
  coasting.positions_m[3][0] = kMissing;
  PassRows forward = WithGap(0, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, coasting, &taken)), 4);
  EXPECT_FALSE(taken[3][0]);
}

TEST(BackwardFill, OnlyGapsNextToAJoinAndToNoDisagreementAreFilled) {
  std::vector<std::vector<bool>> taken;
  // A new backward segment starts inside the gap: nothing says it is this marker.
  BackwardPassRows restarted = Backward();
  for (size_t g = 0; g < 4; ++g) restarted.segment[g][0] = 7;
  PassRows forward = WithGap(0, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, restarted, &taken)), 1);  // group 4, segment 1
  EXPECT_TRUE(taken[4][0]);
  // Measured by both passes, but 2 mm apart everywhere: not the same points.
  BackwardPassRows shifted = Backward();
  for (size_t g = 0; g < 8; ++g) shifted.positions_m[g][0] += Eigen::Vector3d(0.002, 0, 0);
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, shifted, &taken)), 0);
  // Joined after the gap, but 5 cm apart just before it: one of the two was on another marker.
  BackwardPassRows jumped = Backward();
  jumped.positions_m[1][0] += Eigen::Vector3d(0, 0.05, 0);
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, jumped, &taken)), 0);
  // 5 mm apart just before it (near: neither joined nor apart), 5 cm in the group before that.
  jumped.positions_m[1][0] = At(0, 1) + Eigen::Vector3d(0, 0.005, 0);
  jumped.positions_m[0][0] = At(0, 0) + Eigen::Vector3d(0, 0.05, 0);
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, jumped, &taken)), 0);
  // 15 mm apart just before it, on no other marker: a biased measurement, neither; the
  // disagreement farther back is the nearest one.
  jumped.positions_m[1][0] = At(0, 1) + Eigen::Vector3d(0, 0.015, 0);
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, jumped, &taken)), 0);
  jumped.positions_m[0][0] = At(0, 0);  // a join there instead
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, jumped, &taken)), 3);
  // 15 mm from the forward point and within 12 mm of marker 1's: on marker 1, a disagreement.
  PassRows crowded = WithGap(2, 5);
  crowded[1][1] = At(0, 1) + Eigen::Vector3d(0.025, 0, 0);  // marker 1 next to marker 0 there
  jumped.positions_m[1][0] = At(0, 1) + Eigen::Vector3d(0.015, 0, 0);
  EXPECT_EQ(Taken(FillFromBackwardPass(&crowded, {}, jumped, &taken)), 0);
  // A join between the gap and a disagreement farther back: the track agreed since.
  jumped.positions_m[0][0] = At(0, 0) + Eigen::Vector3d(0, 0.05, 0);
  jumped.positions_m[1][0] = At(0, 1);
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, jumped, &taken)), 3);
  // Segment 0: not a track.
  BackwardPassRows untracked = Backward();
  for (size_t g = 0; g < 8; ++g) untracked.segment[g][0] = 0;
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, untracked, &taken)), 0);
  EXPECT_FALSE(std::isfinite(forward[3][0].x()));
}

TEST(BackwardFill, ABackwardPointOnAnotherMarkerIsRefused) {
  BackwardPassRows backward = Backward();
  backward.positions_m[3][0] = At(1, 3) + Eigen::Vector3d(0.011, 0, 0);  // 11 mm from marker 1
  std::vector<std::vector<bool>> taken;
  PassRows forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, backward, &taken)), 2);
  EXPECT_FALSE(taken[3][0]);
  backward.positions_m[3][0] = At(1, 3) + Eigen::Vector3d(0.013, 0, 0);
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, backward, &taken)), 3);
}

// Every marker seen by `cameras` cameras (slots 0 .. cameras-1) in every group.
CameraMasks Seen(int cameras, size_t groups = 8) {
  return CameraMasks(groups, std::vector<uint64_t>(2, (uint64_t{1} << cameras) - 1));
}

// The forward pass put marker 0 5 cm off in group 5 from 2 cameras, next to its gap (2-4); the
// backward pass had it right there from 4.
TEST(BackwardFill, AForwardPointSeenByFewerCamerasIsReplacedAndNoLongerBlocksTheFill) {
  BackwardPassRows backward = Backward();
  backward.camera_mask = Seen(4);
  CameraMasks forward_cameras = Seen(4);
  forward_cameras[5][0] = 0b11;
  const auto wrong_at_5 = [] {
    PassRows forward = WithGap(2, 5);
    forward[5][0] += Eigen::Vector3d(0, 0.05, 0);
    return forward;
  };
  std::vector<std::vector<bool>> taken;
  PassRows forward = wrong_at_5();
  auto counts = FillFromBackwardPass(&forward, forward_cameras, backward, &taken);
  ASSERT_TRUE(counts.ok()) << counts.error();
  EXPECT_EQ(counts->filled, 3);
  EXPECT_EQ(counts->replaced, 1);
  for (size_t g = 2; g <= 5; ++g) {
    EXPECT_TRUE(taken[g][0]) << g;
    EXPECT_EQ(forward[g][0], At(0, g)) << g;
  }
  // As many cameras: nothing says which pass is right, the disagreement stands.
  forward_cameras[5][0] = 0b1111;
  forward = wrong_at_5();
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, forward_cameras, backward, &taken)), 0);
  // Unknown cameras, or the rule off: the same.
  forward = wrong_at_5();
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, backward, &taken)), 0);
  forward_cameras[5][0] = 0b11;
  BackwardFillOptions off;
  off.outvote_views = 0;
  forward = wrong_at_5();
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, forward_cameras, backward, &taken, off)), 0);
  EXPECT_EQ(forward[5][0], At(0, 5) + Eigen::Vector3d(0, 0.05, 0));
}

// 5 mm apart (near), the forward point from 2 cameras, the backward from 3: the backward one.
TEST(BackwardFill, ANearForwardPointSeenByFewerCamerasIsReplaced) {
  BackwardPassRows backward = Backward();
  backward.camera_mask = Seen(3);
  CameraMasks forward_cameras = Seen(3);
  forward_cameras[4][0] = 0b101;
  PassRows forward = Full();
  forward[4][0] += Eigen::Vector3d(0.005, 0, 0);
  std::vector<std::vector<bool>> taken;
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, forward_cameras, backward, &taken)), 1);
  EXPECT_TRUE(taken[4][0]);
  EXPECT_EQ(forward[4][0], At(0, 4));
  // Not a backward point within 12 mm of another marker, nor one with a large error.
  forward = Full();
  forward[4][0] += Eigen::Vector3d(0.005, 0, 0);
  forward[4][1] = At(0, 4) + Eigen::Vector3d(0, 0.011, 0);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, forward_cameras, backward, &taken)), 0);
  backward.rms_px[4][0] = 0.4f;
  forward = Full();
  forward[4][0] += Eigen::Vector3d(0.005, 0, 0);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, forward_cameras, backward, &taken)), 0);
}

// Marker 0 is missing forwards at groups 2-4. At group 3 the forward pass has marker 1 on marker
// 0's place from 2 cameras, and at group 4 4 cm off from 2 cameras; the backward pass has marker
// 0 there from 4 cameras, and marker 1 nowhere at groups 2-3 (as the CMU walk's LMT5 on LTOE's
// blobs at frame 32 of seed 231, just after the take's LTOE glitch).
struct OnAnothersBlobs {
  PassRows forward = WithGap(2, 5);
  CameraMasks forward_cameras = Seen(4);
  BackwardPassRows backward = Backward();
  OnAnothersBlobs() {
    forward[3][1] = At(0, 3) + Eigen::Vector3d(0.004, 0, 0);
    forward[4][1] = At(1, 4) + Eigen::Vector3d(0, 0.04, 0);
    forward_cameras[3][1] = forward_cameras[4][1] = 0b11;
    backward.camera_mask = Seen(4);
    backward.positions_m[2][1] = backward.positions_m[3][1] = kMissing;
  }
};

TEST(BackwardFill, AnotherMarkersForwardPointOnTheFilledOneFromFewerCamerasGoes) {
  OnAnothersBlobs take;
  std::vector<std::vector<bool>> taken;
  auto counts = FillFromBackwardPass(&take.forward, take.forward_cameras, take.backward, &taken);
  ASSERT_TRUE(counts.ok()) << counts.error();
  EXPECT_EQ(counts->filled, 3);
  EXPECT_EQ(counts->taken_back, 1);
  EXPECT_EQ(take.forward[3][0], At(0, 3));
  EXPECT_FALSE(std::isfinite(take.forward[3][1].x()));
  EXPECT_TRUE(taken[3][1]);
}

TEST(BackwardFill, AnotherMarkersForwardPointTheBackwardPassConfirmsNextToItStays) {
  OnAnothersBlobs take;
  take.forward[4][1] = At(1, 4);  // joins the backward pass's marker 1 at group 4
  std::vector<std::vector<bool>> taken;
  auto counts = FillFromBackwardPass(&take.forward, take.forward_cameras, take.backward, &taken);
  ASSERT_TRUE(counts.ok()) << counts.error();
  EXPECT_EQ(counts->taken_back, 0);
  EXPECT_EQ(counts->filled, 2);
  EXPECT_FALSE(std::isfinite(take.forward[3][0].x()));
  EXPECT_EQ(take.forward[3][1], At(0, 3) + Eigen::Vector3d(0.004, 0, 0));
}

TEST(BackwardFill, AnotherMarkersForwardPointFromAsManyCamerasStays) {
  OnAnothersBlobs take;
  take.forward_cameras[3][1] = 0b1111;
  std::vector<std::vector<bool>> taken;
  auto counts = FillFromBackwardPass(&take.forward, take.forward_cameras, take.backward, &taken);
  ASSERT_TRUE(counts.ok()) << counts.error();
  EXPECT_EQ(counts->taken_back, 0);
  EXPECT_FALSE(std::isfinite(take.forward[3][0].x()));
}

// Above 3 times the median reprojection error: not taken.
TEST(BackwardFill, AMeasurementWithALargeErrorIsNotTaken) {
  BackwardPassRows backward = Backward();
  backward.rms_px[3][0] = 0.4f;
  std::vector<std::vector<bool>> taken;
  PassRows forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, backward, &taken)), 2);
  EXPECT_FALSE(taken[3][0]);
  backward.rms_px[3][0] = 0.29f;
  forward = WithGap(2, 5);
  EXPECT_EQ(Taken(FillFromBackwardPass(&forward, {}, backward, &taken)), 3);
}

TEST(BackwardFill, RowsOfDifferentShapesAreAnError) {
  PassRows forward = Full();
  std::vector<std::vector<bool>> taken;
  auto fewer = FillFromBackwardPass(&forward, {}, Backward(7), &taken);
  ASSERT_FALSE(fewer.ok());
  EXPECT_NE(fewer.error().find("7 groups"), std::string::npos) << fewer.error();
  BackwardPassRows narrow = Backward();
  narrow.segment[4].pop_back();
  auto short_row = FillFromBackwardPass(&forward, {}, narrow, &taken);
  ASSERT_FALSE(short_row.ok());
  EXPECT_NE(short_row.error().find("group 4"), std::string::npos) << short_row.error();
}

}  // namespace
}  // namespace mocap
