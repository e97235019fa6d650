// Blob primitives and the full-frame detector: flood fill statistics, ring search order, the
// vectorized row scan, the automatic threshold, and the detector's centroid accuracy on
// anti-aliased discs (RenderDisc), clean and with sensor noise.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "client/source/disc_renderer.h"
#include "client/tracking/blob.h"
#include "client/tracking/blob_detector.h"
#include "client/tracking/threshold.h"

namespace mocap {
namespace {

TEST(FindFirstAbove, FindsEveryPositionAndLength) {
  for (int n = 1; n < 150; n += 7) {
    for (int pos = 0; pos < n; ++pos) {
      std::vector<uint8_t> row(n, 20);
      row[pos] = 21;
      ASSERT_EQ(FindFirstAbove(row.data(), n, 20), pos) << "n=" << n;
      row[pos] = 20;
      ASSERT_EQ(FindFirstAbove(row.data(), n, 20), -1) << "n=" << n;
    }
  }
}

TEST(FloodFillBlob, CountsEightConnectedPixelsAndWeightedCentroid) {
  cv::Mat grey(20, 20, CV_8UC1, cv::Scalar(0));
  grey.at<uint8_t>(5, 5) = 110;  // weight 100 at (5, 5)
  grey.at<uint8_t>(6, 6) = 40;   // diagonal neighbour, weight 30 at (6, 6)
  grey.at<uint8_t>(7, 4) = 200;  // not connected to either
  VisitMap visits;
  visits.Resize(20, 20);
  visits.BeginFrame();
  BlobScratch scratch;
  const Blob blob = FloodFillBlob(grey, 10, 5, 5, &visits, &scratch);
  EXPECT_EQ(blob.area_px, 2);
  EXPECT_EQ(blob.mass, 130);
  // Small blob: weights are grey minus the ring's darkest level (0) over the blob and its ring;
  // (7, 4) is above the threshold but another blob's, so it is left out.
  EXPECT_NEAR(blob.centroid_px.x(), (5 * 110 + 6 * 40) / 150.0, 1e-12);
  EXPECT_NEAR(blob.centroid_px.y(), (5 * 110 + 6 * 40) / 150.0, 1e-12);
  EXPECT_TRUE(visits.Visited(6, 6));
  EXPECT_FALSE(visits.Visited(4, 7));
  EXPECT_FALSE(blob.touches_border);
  visits.BeginFrame();  // a new frame forgets the labels without clearing
  EXPECT_FALSE(visits.Visited(5, 5));
}

TEST(FloodFillBlob, FillsConcaveShapes) {
  cv::Mat grey(30, 30, CV_8UC1, cv::Scalar(0));
  cv::rectangle(grey, cv::Rect(2, 2, 20, 3), cv::Scalar(255), cv::FILLED);    // top bar
  cv::rectangle(grey, cv::Rect(2, 2, 3, 20), cv::Scalar(255), cv::FILLED);    // left bar
  cv::rectangle(grey, cv::Rect(19, 2, 3, 20), cv::Scalar(255), cv::FILLED);   // right bar (U)
  cv::rectangle(grey, cv::Rect(10, 20, 3, 10), cv::Scalar(255), cv::FILLED);  // touches bottom
  VisitMap visits;
  visits.Resize(30, 30);
  visits.BeginFrame();
  BlobScratch scratch;
  const Blob u = FloodFillBlob(grey, 100, 20, 21, &visits, &scratch);  // seed at the U's foot
  EXPECT_EQ(u.area_px, 3 * 60 - 2 * 9);  // three 20x3 bars overlapping in two 3x3 corners
  const Blob bar = FloodFillBlob(grey, 100, 11, 28, &visits, &scratch);
  EXPECT_EQ(bar.area_px, 30);
  EXPECT_TRUE(bar.touches_border);
  EXPECT_EQ(visits.NumBlobs(), 2);
}

// The centroid as blob.h defines it, computed independently from OpenCV's component labels.
Eigen::Vector2d ExpectedCentroid(const cv::Mat& grey, const cv::Mat& labels, int label,
                                 uint8_t threshold) {
  cv::Mat mine = labels == label;
  std::vector<cv::Point> pixels;
  cv::findNonZero(mine, pixels);
  const cv::Rect box = cv::boundingRect(pixels);
  double mass = 0, mass_x = 0, mass_y = 0;
  if (cv::countNonZero(mine) > 400) {  // big blob: (grey - threshold) of its pixels
    for (int y = box.y; y < box.y + box.height; ++y)
      for (int x = box.x; x < box.x + box.width; ++x)
        if (labels.at<int>(y, x) == label) {
          const int w = grey.at<uint8_t>(y, x) - threshold;
          mass += w, mass_x += w * x, mass_y += w * y;
        }
    return {mass_x / mass, mass_y / mass};
  }
  const cv::Rect ring =
      cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) & cv::Rect(0, 0, grey.cols, grey.rows);
  int background = threshold;
  for (int y = ring.y; y < ring.y + ring.height; ++y)
    for (int x = ring.x; x < ring.x + ring.width; ++x)
      if (labels.at<int>(y, x) != label && grey.at<uint8_t>(y, x) <= threshold)
        background = std::min<int>(background, grey.at<uint8_t>(y, x));
  for (int y = ring.y; y < ring.y + ring.height; ++y)
    for (int x = ring.x; x < ring.x + ring.width; ++x) {
      const int g = grey.at<uint8_t>(y, x);
      if (labels.at<int>(y, x) != label && g > threshold) continue;
      const int w = std::max(0, g - background);
      mass += w, mass_x += w * x, mass_y += w * y;
    }
  return {mass_x / mass, mass_y / mass};
}

// Random images: every blob's area and centroid equal those computed independently from
// OpenCV's 8-connected components (large tangled ones and small ones).
TEST(FloodFillBlob, MatchesOpenCVConnectedComponentsOnRandomImages) {
  cv::theRNG().state = 5;
  int small = 0, big = 0;
  for (int trial = 0; trial < 20; ++trial) {
    cv::Mat grey(37, 53, CV_8UC1);
    cv::randu(grey, 0, 256);
    const uint8_t threshold = trial % 2 ? 150 : 220;  // tangled components, or sparse small ones
    cv::Mat binary = grey > threshold, labels;
    const int n = cv::connectedComponents(binary, labels, 8, CV_32S);
    std::vector<int> areas(n, 0);
    for (int y = 0; y < grey.rows; ++y)
      for (int x = 0; x < grey.cols; ++x) ++areas[labels.at<int>(y, x)];
    VisitMap visits;
    visits.Resize(grey.cols, grey.rows);
    visits.BeginFrame();
    BlobScratch scratch;
    for (int y = 0; y < grey.rows; ++y) {
      for (int x = 0; x < grey.cols; ++x) {
        if (grey.at<uint8_t>(y, x) <= threshold || visits.Visited(x, y)) continue;
        const Blob blob = FloodFillBlob(grey, threshold, x, y, &visits, &scratch);
        const int label = labels.at<int>(y, x);
        ASSERT_EQ(blob.area_px, areas[label]) << "trial " << trial;
        const Eigen::Vector2d expected = ExpectedCentroid(grey, labels, label, threshold);
        ASSERT_NEAR(blob.centroid_px.x(), expected.x(), 1e-9) << "trial " << trial ;
        ASSERT_NEAR(blob.centroid_px.y(), expected.y(), 1e-9) << "trial " << trial;
        (areas[label] > 400 ? big : small) += 1;
      }
    }
    EXPECT_EQ(visits.NumBlobs(), n - 1);
  }
  EXPECT_GT(small, 100);
  EXPECT_GT(big, 0);
}

// A 25 mm marker 6 m from a 640x480 webcam is a disc of radius ~1 px: its centroid must still
// be good to a few hundredths of a pixel (the anti-aliased edge below the threshold counts).
TEST(FloodFillBlob, SmallRenderedDiscCentroidIsSubPixel) {
  cv::theRNG().state = 11;
  double sum_sq = 0;
  const int discs = 200;
  for (int i = 0; i < discs; ++i) {
    cv::Mat grey(16, 16, CV_8UC1, cv::Scalar(0));
    const Eigen::Vector2d centre(7 + cv::theRNG().uniform(0.0, 1.0), 7 + cv::theRNG().uniform(0.0, 1.0));
    RenderDisc(&grey, centre, 0.95, 8);
    VisitMap visits;
    visits.Resize(16, 16);
    visits.BeginFrame();
    BlobScratch scratch;
    const auto seed = RingSearch(grey, 16, Eigen::Vector2d(8, 8), 4);
    ASSERT_TRUE(seed.has_value());
    const Blob blob = FloodFillBlob(grey, 16, seed->x(), seed->y(), &visits, &scratch);
    sum_sq += (blob.centroid_px - centre).squaredNorm();
  }
  EXPECT_LT(std::sqrt(sum_sq / discs), 0.04);
}

TEST(RingSearch, ReturnsNearestForegroundWithinRadius) {
  cv::Mat grey(40, 40, CV_8UC1, cv::Scalar(0));
  grey.at<uint8_t>(10, 25) = 255;  // (x 25, y 10): 5 right of (20, 10)
  grey.at<uint8_t>(10, 13) = 255;  // 7 left
  auto hit = RingSearch(grey, 16, Eigen::Vector2d(20, 10), 8);
  ASSERT_TRUE(hit);
  EXPECT_EQ(*hit, Eigen::Vector2i(25, 10));
  EXPECT_FALSE(RingSearch(grey, 16, Eigen::Vector2d(20, 10), 4));
  EXPECT_FALSE(RingSearch(grey, 16, Eigen::Vector2d(-100, 10), 8));  // far outside the image
  hit = RingSearch(grey, 16, Eigen::Vector2d(-3, 10), 20);           // outside, but within reach
  ASSERT_TRUE(hit);
  EXPECT_EQ(*hit, Eigen::Vector2i(13, 10));
}

TEST(RingSearch, SkipsClaimedBlobs) {
  cv::Mat grey(40, 40, CV_8UC1, cv::Scalar(0));
  grey.at<uint8_t>(10, 22) = 255;
  grey.at<uint8_t>(10, 15) = 255;
  VisitMap visits;
  visits.Resize(40, 40);
  visits.BeginFrame();
  BlobScratch scratch;
  FloodFillBlob(grey, 16, 22, 10, &visits, &scratch);
  const std::vector<char> claimed = {1};
  const auto hit = RingSearch(grey, 16, Eigen::Vector2d(20, 10), 8, &visits, &claimed);
  ASSERT_TRUE(hit);
  EXPECT_EQ(*hit, Eigen::Vector2i(15, 10));
}

TEST(AutoThreshold, SitsAboveTheBackgroundNoise) {
  cv::Mat clean(240, 320, CV_8UC1, cv::Scalar(5));
  RenderDisc(&clean, {100, 100}, 4);
  EXPECT_EQ(AutoThreshold(clean), 5 + 8);
  cv::Mat noisy(240, 320, CV_8UC1, cv::Scalar(0));
  cv::theRNG().state = 7;
  cv::randn(noisy, 30, 4);  // sigma 4: margin 6 sigma = 24
  const int level = AutoThreshold(noisy);
  EXPECT_GE(level, 30 + 20);
  EXPECT_LE(level, 30 + 28);
}

TEST(BlobDetector, AppliesAreaShapeAndBorderLimits) {
  cv::Mat grey(100, 200, CV_8UC1, cv::Scalar(0));
  RenderDisc(&grey, {50, 50}, 4);                                              // a marker
  grey.at<uint8_t>(20, 150) = 255;                                             // a speck
  cv::line(grey, {100, 10}, {140, 90}, cv::Scalar(255), 1);                    // a thin streak
  cv::rectangle(grey, cv::Rect(150, 50, 30, 4), cv::Scalar(255), cv::FILLED);  // a bar
  RenderDisc(&grey, {1, 80}, 4);                                               // cut by the border
  BlobDetector detector;
  const auto& blobs = detector.Detect(grey, 16);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_NEAR(blobs[0].centroid_px.x(), 50, 0.05);
  EXPECT_NEAR(blobs[0].centroid_px.y(), 50, 0.05);
}

// Renders `count` discs at random sub-pixel centres; returns the centres.
std::vector<Eigen::Vector2d> RenderRandomDiscs(cv::Mat* grey, int count, double radius,
                                               std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector2d> centres;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d c(20 + 30 * (i % 20) + u(*rng), 20 + 30 * (i / 20) + u(*rng));
    RenderDisc(grey, c, radius);
    centres.push_back(c);
  }
  return centres;
}

double MaxCentroidError(const cv::Mat& grey, const std::vector<Eigen::Vector2d>& centres) {
  BlobDetector detector;
  const auto& blobs = detector.Detect(grey, AutoThreshold(grey));
  EXPECT_EQ(blobs.size(), centres.size());
  double worst = 0;
  for (const auto& c : centres) {
    double nearest = 1e9;
    for (const Blob& b : blobs) nearest = std::min(nearest, (b.centroid_px - c).norm());
    worst = std::max(worst, nearest);
  }
  return worst;
}

TEST(BlobDetector, CentroidErrorOnCleanDiscsBelowFiveHundredths) {
  std::mt19937 rng(11);
  for (const double radius : {1.5, 3.0, 6.0}) {
    cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(0));
    const auto centres = RenderRandomDiscs(&grey, 200, radius, &rng);
    EXPECT_LT(MaxCentroidError(grey, centres), 0.05) << "radius " << radius;
  }
}

TEST(BlobDetector, CentroidErrorWithNoiseBelowTwoTenths) {
  std::mt19937 rng(12);
  cv::theRNG().state = 12;
  for (const double radius : {3.0, 6.0}) {
    cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(0));
    const auto centres = RenderRandomDiscs(&grey, 200, radius, &rng);
    cv::Mat noise(grey.size(), CV_16SC1);
    cv::randn(noise, 10, 3);  // background 10, sensor noise sigma 3 grey levels
    cv::Mat noisy;
    cv::add(grey, noise, noisy, cv::noArray(), CV_8UC1);
    EXPECT_LT(MaxCentroidError(noisy, centres), 0.2) << "radius " << radius;
  }
}

}  // namespace
}  // namespace mocap
