#include "calib/coverage.h"

#include <gtest/gtest.h>

namespace mocap::calib {
namespace {

TEST(ComputeCoverage, MarksTheCellsWithCorners) {
  BoardView view;
  view.corners_px = {{10, 10}, {630, 470}, {330, 250}};
  const Coverage c = ComputeCoverage({view}, cv::Size(640, 480), 8, 6);
  ASSERT_EQ(c.covered.size(), 48u);
  EXPECT_TRUE(c.covered[0]);
  EXPECT_TRUE(c.covered[47]);
  EXPECT_TRUE(c.covered[3 * 8 + 4]);
  EXPECT_FALSE(c.covered[1]);
  EXPECT_DOUBLE_EQ(c.Fraction(), 3.0 / 48);
}

TEST(ComputeCoverage, IgnoresCornersOutsideTheImage) {
  BoardView view;
  view.corners_px = {{-5, 10}, {700, 10}};
  EXPECT_DOUBLE_EQ(ComputeCoverage({view}, cv::Size(640, 480)).Fraction(), 0.0);
}

TEST(DrawCoverage, TintsOnlyUncoveredCells) {
  BoardView view;
  view.corners_px = {{10, 10}};
  cv::Mat image(480, 640, CV_8UC3, cv::Scalar(100, 100, 100));
  DrawCoverage(ComputeCoverage({view}, image.size()), &image);
  EXPECT_EQ(image.at<cv::Vec3b>(10, 10), cv::Vec3b(100, 100, 100));
  EXPECT_GT(image.at<cv::Vec3b>(400, 600)[2], 100);
}

}  // namespace
}  // namespace mocap::calib
