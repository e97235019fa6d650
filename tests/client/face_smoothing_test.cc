// One-Euro smoothing of face tracks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "client/face/one_euro.h"

namespace mocap {
namespace {

double StdDev(const std::vector<double>& v) {
  double mean = 0, sq = 0;
  for (double x : v) mean += x;
  mean /= v.size();
  for (double x : v) sq += (x - mean) * (x - mean);
  return std::sqrt(sq / v.size());
}

TEST(OneEuroFilter, SmoothsJitterOnAStillMarker) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.5);
  OneEuroFilter filter;
  std::vector<double> raw, smooth;
  for (int f = 0; f < 300; ++f) {
    raw.push_back(100 + noise(rng));
    smooth.push_back(filter.Filter(raw.back(), f / 30.0));
  }
  raw.erase(raw.begin(), raw.begin() + 30);
  smooth.erase(smooth.begin(), smooth.begin() + 30);
  EXPECT_LT(StdDev(smooth), 0.4 * StdDev(raw));
}

TEST(OneEuroFilter, FollowsFastMotionWithLittleLag) {
  // 300 px/s ramp: the speed term raises the cutoff, so the lag stays small.
  OneEuroFilter fast({1.0, 0.05, 1.0}), plain({1.0, 0.0, 1.0});
  double lag_fast = 0, lag_plain = 0;
  for (int f = 0; f < 60; ++f) {
    const double t = f / 30.0, x = 300 * t;
    lag_fast = x - fast.Filter(x, t);
    lag_plain = x - plain.Filter(x, t);
  }
  EXPECT_LT(lag_fast, 3.0);
  EXPECT_GT(lag_plain, 5 * lag_fast);
}

TEST(SmoothTrack, GapsStayGapsAndRestartTheFilter) {
  std::vector<std::optional<cv::Point2f>> track = {cv::Point2f(0, 0), cv::Point2f(0, 0),
                                                   std::nullopt, cv::Point2f(50, -50)};
  const std::vector<double> t = {0, 0.04, 0.08, 0.12};
  const auto out = SmoothTrack(track, t, {});
  EXPECT_FALSE(out[2].has_value());
  ASSERT_TRUE(out[3].has_value());
  EXPECT_FLOAT_EQ(out[3]->x, 50);  // restarted: the first sample passes unchanged
  EXPECT_FLOAT_EQ(out[3]->y, -50);
}

}  // namespace
}  // namespace mocap
