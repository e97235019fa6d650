#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "common/synth/disc_renderer.h"

namespace mocap {
namespace {

Eigen::Vector2d WeightedCentroid(const cv::Mat& image) {
  double sum = 0, sx = 0, sy = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const double v = image.at<uchar>(r, c);
      sum += v;
      sx += v * c;
      sy += v * r;
    }
  }
  return {sx / sum, sy / sum};
}

TEST(RenderDisc, CentroidMatchesCentreAtSubPixelOffsets) {
  for (const double radius : {1.0, 2.5, 6.0}) {
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector2d centre(20.0 + 0.137 * i, 17.0 + 0.091 * i);
      cv::Mat image(40, 40, CV_8UC1, cv::Scalar(0));
      RenderDisc(&image, centre, radius);
      EXPECT_LT((WeightedCentroid(image) - centre).norm(), 0.05)
          << "radius " << radius << " centre " << centre.transpose();
    }
  }
}

TEST(RenderDisc, TotalIntensityIsDiscArea) {
  cv::Mat image(64, 64, CV_8UC1, cv::Scalar(0));
  const double radius = 10.3;
  RenderDisc(&image, {31.2, 30.7}, radius);
  const double area = cv::sum(image)[0] / 255.0;
  EXPECT_NEAR(area, M_PI * radius * radius, 0.01 * M_PI * radius * radius);
  // Fully covered interior pixel is saturated white; far pixel untouched.
  EXPECT_EQ(image.at<uchar>(31, 31), 255);
  EXPECT_EQ(image.at<uchar>(0, 0), 0);
}

TEST(RenderDisc, OnlyBoundingBoxTouched) {
  cv::Mat image(50, 50, CV_8UC1, cv::Scalar(7));
  RenderDisc(&image, {25.0, 25.0}, 3.0);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      if (std::abs(r - 25) > 3 || std::abs(c - 25) > 3) {
        ASSERT_EQ(image.at<uchar>(r, c), 7) << r << "," << c;
      }
    }
  }
}

TEST(RenderDisc, SaturatingAdd) {
  cv::Mat image(20, 20, CV_8UC1, cv::Scalar(200));
  RenderDisc(&image, {10.0, 10.0}, 4.0);
  EXPECT_EQ(image.at<uchar>(10, 10), 255);
  RenderDisc(&image, {10.0, 10.0}, 4.0);
  EXPECT_EQ(image.at<uchar>(10, 10), 255);
}

TEST(RenderDisc, ClippedAtImageBorder) {
  cv::Mat image(10, 10, CV_8UC1, cv::Scalar(0));
  RenderDisc(&image, {0.0, 9.0}, 3.0);
  EXPECT_EQ(image.at<uchar>(9, 0), 255);
  RenderDisc(&image, {-50.0, -50.0}, 3.0);  // entirely outside: no crash, nothing drawn
  cv::Mat empty(10, 10, CV_8UC1, cv::Scalar(0));
  RenderDisc(&empty, {5.0, 5.0}, -1.0);
  RenderDisc(&empty, {std::nan(""), 5.0}, 2.0);
  EXPECT_EQ(cv::countNonZero(empty), 0);
}

TEST(RenderDisc, SmallDiscPartialCoverage) {
  cv::Mat image(10, 10, CV_8UC1, cv::Scalar(0));
  RenderDisc(&image, {5.0, 5.0}, 0.3);  // area 0.28 px, inside one pixel
  EXPECT_GT(image.at<uchar>(5, 5), 40);
  EXPECT_LT(image.at<uchar>(5, 5), 110);
  EXPECT_EQ(cv::countNonZero(image), 1);
}

}  // namespace
}  // namespace mocap
