// The forward result's gaps filled from the backward pass only where the backward track joins
// the forward one (server/export/backward_fill.h).
#include "server/export/backward_fill.h"

#include <gtest/gtest.h>

#include "common/formats/marker_take.h"

namespace mocap {
namespace {

const Eigen::Vector3d kMissing = MarkerTake::Missing();

// Two markers, 8 groups: marker 0 moves 1 cm per group along x, marker 1 stays 0.5 m away.
Eigen::Vector3d At(size_t m, size_t g) {
  return Eigen::Vector3d(0.01 * static_cast<double>(g), 0.5 * static_cast<double>(m), 1);
}
PassRows Full(size_t groups = 8) {
  PassRows rows(groups);
  for (size_t g = 0; g < groups; ++g) rows[g] = {At(0, g), At(1, g)};
  return rows;
}

// Every backward measurement with a reprojection error of 0.1 px.
PassErrors Errors(const PassRows& rows) {
  PassErrors errors(rows.size());
  for (size_t g = 0; g < rows.size(); ++g) errors[g].assign(rows[g].size(), 0.1f);
  return errors;
}

TEST(BackwardFill, AGapIsTakenWhereTheBackwardTrackJoinsTheForwardOne) {
  PassRows forward = Full();
  for (size_t g = 2; g < 5; ++g) forward[g][0] = kMissing;
  const PassRows backward = Full();
  std::vector<std::vector<bool>> taken;
  auto count = FillFromBackwardPass(&forward, backward, Errors(backward), &taken);
  ASSERT_TRUE(count.ok()) << count.error();
  EXPECT_EQ(*count, 3);
  for (size_t g = 0; g < 8; ++g) {
    EXPECT_EQ(taken[g][0], g >= 2 && g < 5) << g;
    EXPECT_FALSE(taken[g][1]);
    EXPECT_EQ(forward[g][0], At(0, g)) << g;
  }
}

TEST(BackwardFill, TheStartOfTheTakeIsTakenFromTheJoin) {
  PassRows forward = Full();
  for (size_t g = 0; g < 4; ++g) forward[g][1] = kMissing;
  std::vector<std::vector<bool>> taken;
  EXPECT_EQ(*FillFromBackwardPass(&forward, Full(), Errors(Full()), &taken), 4);
}

TEST(BackwardFill, NoJoinNoFill) {
  std::vector<std::vector<bool>> taken;
  // Backwards the track starts inside the gap: nothing says it is this marker.
  PassRows forward = Full();
  PassRows backward = Full();
  for (size_t g = 2; g < 5; ++g) forward[g][0] = kMissing;
  backward[5][0] = kMissing;
  EXPECT_EQ(*FillFromBackwardPass(&forward, backward, Errors(backward), &taken), 0);
  // Both measured it after the gap, 2 mm apart: two different points.
  backward = Full();
  backward[5][0] += Eigen::Vector3d(0.002, 0, 0);
  EXPECT_EQ(*FillFromBackwardPass(&forward, backward, Errors(backward), &taken), 0);
  // Joined after the gap, but disagreeing before it: the backward track jumped inside it.
  backward = Full();
  backward[1][0] += Eigen::Vector3d(0, 0.05, 0);
  EXPECT_EQ(*FillFromBackwardPass(&forward, backward, Errors(backward), &taken), 0);
  // The gap reaches the take's end: the backward track started there.
  forward = Full();
  for (size_t g = 5; g < 8; ++g) forward[g][0] = kMissing;
  EXPECT_EQ(*FillFromBackwardPass(&forward, Full(), Errors(Full()), &taken), 0);
  EXPECT_FALSE(std::isfinite(forward[7][0].x()));
}

TEST(BackwardFill, ABackwardPointOnAnotherMarkerIsRefused) {
  PassRows forward = Full();
  PassRows backward = Full();
  for (size_t g = 2; g < 5; ++g) forward[g][0] = kMissing;
  backward[3][0] = At(1, 3) + Eigen::Vector3d(0.011, 0, 0);  // within 12 mm of marker 1
  std::vector<std::vector<bool>> taken;
  EXPECT_EQ(*FillFromBackwardPass(&forward, backward, Errors(backward), &taken), 0);
  backward[3][0] = At(1, 3) + Eigen::Vector3d(0.013, 0, 0);
  EXPECT_EQ(*FillFromBackwardPass(&forward, backward, Errors(backward), &taken), 3);
}

// A measurement 4 times the median error is no measurement: the run joins no more.
TEST(BackwardFill, AMeasurementWithALargeErrorEndsTheRun) {
  PassRows forward = Full();
  for (size_t g = 2; g < 5; ++g) forward[g][0] = kMissing;
  const PassRows backward = Full();
  PassErrors errors = Errors(backward);
  errors[3][0] = 0.4f;
  std::vector<std::vector<bool>> taken;
  EXPECT_EQ(*FillFromBackwardPass(&forward, backward, errors, &taken), 1);  // group 4 only
  EXPECT_TRUE(taken[4][0]);
  EXPECT_FALSE(taken[3][0] || taken[2][0]);
  // Below 3 times the median: measured.
  forward = Full();
  for (size_t g = 2; g < 5; ++g) forward[g][0] = kMissing;
  errors[3][0] = 0.29f;
  EXPECT_EQ(*FillFromBackwardPass(&forward, backward, errors, &taken), 3);
}

TEST(BackwardFill, RowsOfDifferentShapesAreAnError) {
  PassRows forward = Full();
  std::vector<std::vector<bool>> taken;
  auto fewer = FillFromBackwardPass(&forward, Full(7), Errors(Full(7)), &taken);
  ASSERT_FALSE(fewer.ok());
  EXPECT_NE(fewer.error().find("7 groups"), std::string::npos) << fewer.error();
  PassRows narrow = Full();
  narrow[4].pop_back();
  auto short_row = FillFromBackwardPass(&forward, narrow, Errors(narrow), &taken);
  ASSERT_FALSE(short_row.ok());
  EXPECT_NE(short_row.error().find("group 4 has 1 markers"), std::string::npos)
      << short_row.error();
}

}  // namespace
}  // namespace mocap
