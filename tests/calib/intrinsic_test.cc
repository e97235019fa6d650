// Intrinsic calibration on OpenCV's real sample photographs (tests/data/chessboard, 9x6).
// Reference (OpenCV 4.6 calibrateCamera, default flags, 11x11 half-window sub-pixel corners):
// RMS 0.408 px, fx 536.1, fy 536.0, cx 342.4, cy 235.5.
#include "calib/intrinsic.h"

#include <gtest/gtest.h>

#include <cmath>

#include "calib/views.h"

namespace mocap::calib {
namespace {

const std::string kData = std::string(MOCAP_TEST_DATA_DIR) + "/chessboard";

TEST(CalibrateIntrinsics, OpenCvSampleImagesMeetTheTargets) {
  auto files = ExpandImagePatterns({kData + "/left*.jpg"});
  ASSERT_TRUE(files.ok()) << files.error();
  ASSERT_EQ(files->size(), 13u);
  const BoardSpec board{9, 6, 0.025};
  auto detected = DetectBoardInFiles(*files, board, {}, nullptr);
  ASSERT_TRUE(detected.ok()) << detected.error();
  EXPECT_EQ(detected->views.size(), 13u);
  EXPECT_TRUE(detected->skipped.empty());
  auto result = CalibrateIntrinsics(detected->views, board, detected->image_size);
  ASSERT_TRUE(result.ok()) << result.error();
  EXPECT_LE(result->rms_px, 0.41);
  EXPECT_NEAR(result->camera.intrinsics.fx, 536.1, 0.005 * 536.1);
  EXPECT_NEAR(result->camera.intrinsics.fy, 536.0, 0.005 * 536.0);
  EXPECT_NEAR(result->camera.intrinsics.cx, 342.4, 5.0);
  EXPECT_NEAR(result->camera.intrinsics.cy, 235.5, 5.0);
  ASSERT_EQ(result->views.size(), 13u);
  double sum_sq = 0;
  for (const ViewResult& v : result->views) sum_sq += v.rms_px * v.rms_px;
  // Every view has the same number of corners, so the overall RMS is the RMS of the views'.
  EXPECT_NEAR(std::sqrt(sum_sq / 13), result->rms_px, 1e-3);
}

TEST(CalibrateIntrinsics, TooFewViewsIsAnError) {
  auto files = ExpandImagePatterns({kData + "/left01.jpg", kData + "/left02.jpg"});
  ASSERT_TRUE(files.ok());
  const BoardSpec board{9, 6, 0.025};
  auto detected = DetectBoardInFiles(*files, board, {}, nullptr);
  ASSERT_TRUE(detected.ok());
  auto result = CalibrateIntrinsics(detected->views, board, detected->image_size);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.error().find("need at least 3"), std::string::npos) << result.error();
}

TEST(DetectBoardInFiles, WrongBoardSizeListsTheImageAsSkipped) {
  const BoardSpec wrong{7, 7, 0.025};
  auto detected = DetectBoardInFiles({kData + "/left01.jpg"}, wrong, {}, nullptr);
  ASSERT_TRUE(detected.ok());
  EXPECT_TRUE(detected->views.empty());
  ASSERT_EQ(detected->skipped.size(), 1u);
}

TEST(DetectBoardInFiles, UnreadableImageNamesTheFile) {
  const std::string bogus = kData + "/README.md";
  auto detected = DetectBoardInFiles({bogus}, BoardSpec{}, {}, nullptr);
  ASSERT_FALSE(detected.ok());
  EXPECT_NE(detected.error().find(bogus), std::string::npos) << detected.error();
}

TEST(ExpandImagePatterns, NoMatchNamesThePattern) {
  auto files = ExpandImagePatterns({kData + "/nothing*.jpg"});
  ASSERT_FALSE(files.ok());
  EXPECT_NE(files.error().find("nothing*.jpg"), std::string::npos);
}

}  // namespace
}  // namespace mocap::calib
