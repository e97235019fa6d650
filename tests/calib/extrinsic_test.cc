#include "calib/extrinsic.h"

#include <gtest/gtest.h>

#include "tests/testing/synthetic_cameras.h"

namespace mocap::calib {
namespace {

// Projects the board's corners (in the world frame it defines) through `camera`.
std::vector<cv::Point2f> ProjectBoard(const Camera& camera, const BoardSpec& board) {
  std::vector<cv::Point2f> corners;
  for (const cv::Point3d& p : BoardCornersInWorld(board)) {
    const auto pixel = camera.ProjectToPixel({p.x, p.y, p.z});
    corners.emplace_back(static_cast<float>(pixel->x()), static_cast<float>(pixel->y()));
  }
  return corners;
}

TEST(EstimateExtrinsic, RecoversTheCameraAboveAFloorBoard) {
  const BoardSpec board{9, 6, 0.03};
  // 1.5 m above a board on the floor, looking down at it from the side.
  const Camera truth = testing::LookAtCamera({0.8, -1.2, 1.5}, {0.12, -0.075, 0}, 500,
                                             Distortion{-0.1, 0.02, 0, 0, 0});
  Camera intrinsics_only = truth;
  intrinsics_only.rotation_cam_from_world.setIdentity();
  intrinsics_only.translation_cam_from_world.setZero();
  auto result = EstimateExtrinsic(intrinsics_only, ProjectBoard(truth, board), board);
  ASSERT_TRUE(result.ok()) << result.error();
  EXPECT_LT(result->rms_px, 1e-3);
  EXPECT_LT((result->camera.CenterInWorld() - truth.CenterInWorld()).norm(), 1e-4);
  EXPECT_TRUE(result->camera.rotation_cam_from_world.isApprox(truth.rotation_cam_from_world, 1e-5));
  EXPECT_GT(result->camera.CenterInWorld().z(), 0);  // Z up: the camera is above the floor
}

TEST(EstimateExtrinsic, WrongCornerCountIsAnError) {
  const BoardSpec board{9, 6, 0.03};
  EXPECT_FALSE(EstimateExtrinsic(testing::LookAtCamera({0, 0, 2}, {0, 1, 0}), {}, board).ok());
}

TEST(BoardCornersInWorld, ZOutOfTheFaceYAgainstTheRows) {
  const auto corners = BoardCornersInWorld(BoardSpec{3, 2, 0.1});
  ASSERT_EQ(corners.size(), 6u);
  EXPECT_DOUBLE_EQ(corners[1].x, 0.1);
  EXPECT_DOUBLE_EQ(corners[3].y, -0.1);
  EXPECT_DOUBLE_EQ(corners[5].z, 0.0);
}

}  // namespace
}  // namespace mocap::calib
