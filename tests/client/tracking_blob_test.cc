// Blob primitives and the full-frame detector: the labeller's statistics (one blob in a window
// that grows, and the whole frame in one pass, both against OpenCV's components), the frame's
// blob index, ring search order, the vectorized row scan, the automatic threshold, and the
// detector's centroid accuracy on anti-aliased discs (RenderDisc), clean and with sensor noise.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>

#include "common/synth/disc_renderer.h"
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

TEST(BlobLabeller, CountsEightConnectedPixelsAndWeightedCentroid) {
  cv::Mat grey(20, 20, CV_8UC1, cv::Scalar(0));
  grey.at<uint8_t>(5, 5) = 110;  // weight 100 at (5, 5)
  grey.at<uint8_t>(6, 6) = 40;   // diagonal neighbour, weight 30 at (6, 6)
  grey.at<uint8_t>(7, 4) = 200;  // not connected to either
  BlobLabeller labeller;
  const Blob blob = labeller.BlobAt(grey, 10, 5, 5);
  EXPECT_EQ(blob.area_px, 2);
  EXPECT_EQ(blob.mass, 130);
  // Small blob: weights are grey minus the ring's darkest level (0) over the blob and its ring;
  // (7, 4) is above the threshold but another blob's, so it is left out.
  EXPECT_NEAR(blob.centroid_px.x(), (5 * 110 + 6 * 40) / 150.0, 1e-12);
  EXPECT_NEAR(blob.centroid_px.y(), (5 * 110 + 6 * 40) / 150.0, 1e-12);
  EXPECT_FALSE(blob.touches_border);
  FrameBlobs blobs;
  EXPECT_EQ(labeller.AddLastBlobTo(&blobs), 0);
  EXPECT_EQ(blobs.Find(5, 5), 0);
  EXPECT_EQ(blobs.Find(6, 6), 0);
  EXPECT_EQ(blobs.Find(4, 7), -1);
  EXPECT_EQ(blobs.Find(6, 5), -1);  // inside the box, not in the blob
  blobs.Clear();                    // a new frame forgets the blobs
  EXPECT_EQ(blobs.Find(5, 5), -1);
}

TEST(FrameBlobs, FindsBlobsAcrossGridCellsAndBeyondTheGrid) {
  FrameBlobs blobs;
  Blob a;  // a 4x4 square across the 32-pixel cell corner at (32, 64)
  a.min_x = 30, a.max_x = 33, a.min_y = 62, a.max_y = 65;
  EXPECT_EQ(blobs.Add(a, {{62, 30, 33}, {63, 30, 33}, {64, 30, 33}, {65, 30, 33}}), 0);
  Blob b;  // bit rows: an L at (100..101, 200..201) without (101, 200)
  b.min_x = 100, b.max_x = 101, b.min_y = 200, b.max_y = 201;
  const uint64_t rows[] = {0b01, 0b11};
  EXPECT_EQ(blobs.AddRows(b, rows), 1);
  EXPECT_EQ(blobs.Find(30, 62), 0);
  EXPECT_EQ(blobs.Find(33, 65), 0);
  EXPECT_EQ(blobs.Find(34, 65), -1);
  EXPECT_EQ(blobs.Find(100, 200), 1);
  EXPECT_EQ(blobs.Find(101, 200), -1);
  EXPECT_EQ(blobs.Find(101, 201), 1);
  EXPECT_EQ(blobs.Find(500, 500), -1);
  Blob far;  // past the grid (2048 px): every box is checked from then on
  far.min_x = far.max_x = 3000, far.min_y = far.max_y = 10;
  EXPECT_EQ(blobs.Add(far, {{10, 3000, 3000}}), 2);
  EXPECT_EQ(blobs.Find(3000, 10), 2);
  EXPECT_EQ(blobs.Find(33, 65), 0);
  EXPECT_EQ(blobs.Find(2999, 10), -1);
  blobs.Clear();
  EXPECT_EQ(blobs.Find(33, 65), -1);
  EXPECT_EQ(blobs.size(), 0);
}

TEST(BlobLabeller, FillsConcaveShapesBeyondItsFirstWindow) {
  cv::Mat grey(30, 30, CV_8UC1, cv::Scalar(0));
  cv::rectangle(grey, cv::Rect(2, 2, 20, 3), cv::Scalar(255), cv::FILLED);    // top bar
  cv::rectangle(grey, cv::Rect(2, 2, 3, 20), cv::Scalar(255), cv::FILLED);    // left bar
  cv::rectangle(grey, cv::Rect(19, 2, 3, 20), cv::Scalar(255), cv::FILLED);   // right bar (U)
  cv::rectangle(grey, cv::Rect(10, 20, 3, 10), cv::Scalar(255), cv::FILLED);  // touches bottom
  BlobLabeller labeller;
  // Seed at the U's foot, first window 3x3 around it: the U leaves it, and comes back into
  // windows that hold only part of it.
  const Blob u = labeller.BlobAt(grey, 100, 20, 21, cv::Rect(19, 20, 3, 3));
  EXPECT_EQ(u.area_px, 3 * 60 - 2 * 9);  // three 20x3 bars overlapping in two 3x3 corners
  EXPECT_EQ(u.min_x, 2);
  EXPECT_EQ(u.max_y, 21);
  EXPECT_EQ(static_cast<int>(labeller.LastBlobRuns().size()), 3 + 17 * 2);
  const Blob bar = labeller.BlobAt(grey, 100, 11, 28);
  EXPECT_EQ(bar.area_px, 30);
  EXPECT_TRUE(bar.touches_border);
  EXPECT_FALSE(u.touches_border);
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
  const cv::Rect ring = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) &
                        cv::Rect(0, 0, grey.cols, grey.rows);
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
// OpenCV's 8-connected components (large tangled ones and small ones), found from a seed (small
// first windows, so that most must grow) and by the whole-frame pass alike.
TEST(BlobLabeller, MatchesOpenCVConnectedComponentsOnRandomImages) {
  cv::theRNG().state = 5;
  int small = 0, big = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // Narrow images (windows up to 64 px wide: bit masks) and wide ones (runs) alike.
    cv::Mat grey(37, trial < 20 ? 53 : 157, CV_8UC1);
    cv::randu(grey, 0, 256);
    const uint8_t threshold = trial % 2 ? 150 : 220;  // tangled components, or sparse small ones
    cv::Mat binary = grey > threshold, labels;
    const int n = cv::connectedComponents(binary, labels, 8, CV_32S);
    std::vector<int> areas(n, 0);
    for (int y = 0; y < grey.rows; ++y)
      for (int x = 0; x < grey.cols; ++x) ++areas[labels.at<int>(y, x)];
    BlobLabeller labeller;
    FrameBlobs found;
    std::vector<std::vector<BlobRun>> runs;
    std::vector<Eigen::Vector2d> expected(n);
    for (int y = 0; y < grey.rows; ++y) {
      for (int x = 0; x < grey.cols; ++x) {
        if (grey.at<uint8_t>(y, x) <= threshold || found.Find(x, y) >= 0) continue;
        const Blob blob = labeller.BlobAt(grey, threshold, x, y, cv::Rect(x - 1, y - 1, 3, 3));
        labeller.AddLastBlobTo(&found);
        runs.push_back(labeller.LastBlobRuns());
        const int label = labels.at<int>(y, x);
        ASSERT_EQ(blob.area_px, areas[label]) << "trial " << trial;
        expected[label] = ExpectedCentroid(grey, labels, label, threshold);
        ASSERT_NEAR(blob.centroid_px.x(), expected[label].x(), 1e-9) << "trial " << trial;
        ASSERT_NEAR(blob.centroid_px.y(), expected[label].y(), 1e-9) << "trial " << trial;
        (areas[label] > 400 ? big : small) += 1;
      }
    }
    EXPECT_EQ(found.size(), n - 1);
    // The whole frame in one pass: the same blobs, in raster order of their first pixel.
    std::vector<Blob> all;
    labeller.LabelFrame(grey, threshold, nullptr, nullptr, &all);
    ASSERT_EQ(static_cast<int>(all.size()), n - 1) << "trial " << trial;
    for (int b = 0; b < found.size(); ++b) {
      EXPECT_EQ(all[b].area_px, found[b].area_px) << "trial " << trial << " blob " << b;
      EXPECT_EQ(all[b].mass, found[b].mass);
      EXPECT_EQ(all[b].centroid_px, found[b].centroid_px);
      EXPECT_EQ(std::tie(all[b].min_x, all[b].min_y, all[b].max_x, all[b].max_y),
                std::tie(found[b].min_x, found[b].min_y, found[b].max_x, found[b].max_y));
      EXPECT_EQ(all[b].touches_border, found[b].touches_border);
    }
    // Blobs already known (here every other one) are not reported again.
    FrameBlobs some;
    for (int b = 0; b < found.size(); b += 2) {
      some.Add(found[b], runs[b]);
    }
    std::vector<Blob> rest;
    labeller.LabelFrame(grey, threshold, &some, nullptr, &rest);
    EXPECT_EQ(static_cast<int>(rest.size()), (n - 1) / 2) << "trial " << trial;
  }
  EXPECT_GT(small, 100);
  EXPECT_GT(big, 0);
}

// A 25 mm marker 6 m from a 640x480 webcam is a disc of radius ~1 px: its centroid must still
// be good to a few hundredths of a pixel (the anti-aliased edge below the threshold counts).
TEST(BlobLabeller, SmallRenderedDiscCentroidIsSubPixel) {
  cv::theRNG().state = 11;
  double sum_sq = 0;
  const int discs = 200;
  for (int i = 0; i < discs; ++i) {
    cv::Mat grey(16, 16, CV_8UC1, cv::Scalar(0));
    const Eigen::Vector2d centre(7 + cv::theRNG().uniform(0.0, 1.0),
                                 7 + cv::theRNG().uniform(0.0, 1.0));
    RenderDisc(&grey, centre, 0.95, 8);
    BlobLabeller labeller;
    const auto seed = RingSearch(grey, 16, Eigen::Vector2d(8, 8), 4);
    ASSERT_TRUE(seed.has_value());
    const Blob blob = labeller.BlobAt(grey, 16, seed->x(), seed->y());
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
  BlobLabeller labeller;
  FrameBlobs blobs;
  labeller.BlobAt(grey, 16, 22, 10);
  labeller.AddLastBlobTo(&blobs);
  const std::vector<char> claimed = {1};
  const auto hit = RingSearch(grey, 16, Eigen::Vector2d(20, 10), 8, &blobs, &claimed);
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
