// CalibrateRig on a rig rendered with known truth (tests/calib/rendered_rig.h): 3 distorted
// cameras, 8 board poses, 640x480. Targets of the calibration issue: focal lengths within 0.5%,
// relative rotations within 0.2 degrees, camera centres within 5 mm.
#include "calib/rig.h"

#include <gtest/gtest.h>

#include "tests/calib/rendered_rig.h"

namespace mocap::calib {
namespace {

const BoardSpec kBoard{9, 6, 0.06};

class RenderedRigTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { rig_ = new testing::RenderedRig(testing::MakeRenderedRig(3, 8, kBoard)); }
  static void TearDownTestSuite() { delete rig_; }
  static testing::RenderedRig* rig_;
};
testing::RenderedRig* RenderedRigTest::rig_ = nullptr;

TEST_F(RenderedRigTest, RecoversTheTruth) {
  ASSERT_GE(rig_->detections, 20) << "the board must be found in most rendered views";
  auto result = CalibrateRig(rig_->inputs, kBoard);
  ASSERT_TRUE(result.ok()) << result.error();
  ASSERT_EQ(result->cameras.size(), 3u);
  EXPECT_LT(result->rms_px, 0.15);
  const Camera& est0 = result->cameras[0].camera.camera;
  for (size_t i = 0; i < 3; ++i) {
    const Camera& est = result->cameras[i].camera.camera;
    const Camera& truth = rig_->truth[i];
    EXPECT_NEAR(est.intrinsics.fx, truth.intrinsics.fx, 0.005 * truth.intrinsics.fx) << i;
    EXPECT_NEAR(est.intrinsics.fy, truth.intrinsics.fy, 0.005 * truth.intrinsics.fy) << i;
    if (i == 0) continue;
    EXPECT_LT(testing::AngleDeg(testing::RelativeRotation(est, est0),
                                testing::RelativeRotation(truth, rig_->truth[0])), 0.2) << i;
    EXPECT_LT((testing::CentreInCam0(est, est0) - testing::CentreInCam0(truth, rig_->truth[0])).norm(),
              0.005) << i;
  }
  EXPECT_GT(result->accuracy.moments, 4);
  EXPECT_LT(result->accuracy.rms_mm, 1.0);
}

TEST_F(RenderedRigTest, WorldIsTheFirstBoardSeenByCameraZero) {
  auto result = CalibrateRig(rig_->inputs, kBoard);
  ASSERT_TRUE(result.ok()) << result.error();
  const auto& pose = result->world_from_board[result->world_moment];
  ASSERT_TRUE(pose.has_value());
  // The board defining the world sits at the origin, Z out of its face (180 deg about X).
  EXPECT_LT(pose->translation().norm(), 1e-9);
  EXPECT_NEAR(pose->linear()(1, 1), -1.0, 1e-9);
  // Every camera sees the world origin in front of it: Z out of the face points at them.
  for (const RigCameraResult& c : result->cameras)
    EXPECT_GT(c.camera.camera.CenterInWorld().z(), 0) << c.camera.name;
}

TEST_F(RenderedRigTest, CameraSharingNoMomentIsNamed) {
  std::vector<RigCameraInput> inputs = rig_->inputs;
  // cam2 keeps only the moments cams 0 and 1 lose: it shares none with them.
  for (size_t m = 0; m < inputs[0].views.size(); ++m) {
    if (m % 2 == 0) {
      inputs[2].views[m].reset();
    } else {
      inputs[0].views[m].reset();
      inputs[1].views[m].reset();
    }
  }
  auto result = CalibrateRig(inputs, kBoard);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().find("cam2"), std::string::npos) << result.error();
}

TEST(CalibrateRig, NeedsTwoCameras) {
  EXPECT_FALSE(CalibrateRig({RigCameraInput{}}, kBoard).ok());
}

}  // namespace
}  // namespace mocap::calib
