#include "calib/board.h"

#include <gtest/gtest.h>

namespace mocap::calib {
namespace {

TEST(ParseBoardSize, Nominal) {
  auto size = ParseBoardSize("9x6");
  ASSERT_TRUE(size.ok()) << size.error();
  EXPECT_EQ(size->width, 9);
  EXPECT_EQ(size->height, 6);
}

TEST(ParseBoardSize, RejectsMalformedAndTiny) {
  for (const char* bad : {"9", "9x", "x6", "9x6x2", "1x6", "9by6", "-9x6", "9x6x"}) {
    auto size = ParseBoardSize(bad);
    EXPECT_FALSE(size.ok()) << bad;
    if (!size.ok()) {
      EXPECT_NE(size.error().find(bad), std::string::npos) << size.error();
    }
  }
}

TEST(BoardObjectPoints, RowByRowInMetres) {
  const BoardSpec board{4, 3, 0.03};
  const auto points = BoardObjectPoints(board);
  ASSERT_EQ(points.size(), 12u);
  EXPECT_FLOAT_EQ(points[0].x, 0.f);
  EXPECT_FLOAT_EQ(points[1].x, 0.03f);
  EXPECT_FLOAT_EQ(points[4].y, 0.03f);
  EXPECT_FLOAT_EQ(points[4].x, 0.f);
  EXPECT_FLOAT_EQ(points[11].z, 0.f);
}

TEST(SubPixHalfWindow, FollowsTheBoardSizeInTheImage) {
  const DetectionOptions options;
  // A small, distant board: squares of 8 px must not get the usual 11 px half-window.
  EXPECT_EQ(SubPixHalfWindow(8.0, options), 4);
  EXPECT_EQ(SubPixHalfWindow(3.0, options), options.min_half_window_px);
  EXPECT_EQ(SubPixHalfWindow(100.0, options), options.max_half_window_px);
}

TEST(MinNeighbourDistancePx, SmallestOfRowsAndColumns) {
  const BoardSpec board{3, 2, 0.02};
  std::vector<cv::Point2f> corners;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c) corners.emplace_back(10.f * c, 7.f * r);
  EXPECT_FLOAT_EQ(static_cast<float>(MinNeighbourDistancePx(corners, board)), 7.f);
}

TEST(DetectBoard, EmptyImageIsNotFound) {
  EXPECT_FALSE(DetectBoard(cv::Mat(), BoardSpec{}).has_value());
  EXPECT_FALSE(DetectBoard(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), BoardSpec{}).has_value());
}

}  // namespace
}  // namespace mocap::calib
