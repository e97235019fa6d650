#include "server/export/filters.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mocap {
namespace {

MarkerTake Series(const std::vector<double>& x) {
  MarkerTake take;
  take.marker_names = {"M"};
  take.frame_rate_hz = 100;
  for (double v : x) take.positions.push_back({Eigen::Vector3d(v, 2 * v, -v)});
  return take;
}

std::vector<double> Sine(double hz, int n, double rate = 100) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = std::sin(2 * M_PI * hz * i / rate);
  return x;
}

double Rms(const std::vector<double>& x, int from, int to) {
  double s = 0;
  for (int i = from; i < to; ++i) s += x[i] * x[i];
  return std::sqrt(s / (to - from));
}

TEST(Butterworth, PassesSlowMotionWithoutLagAndStopsFastNoise) {
  const int n = 1000;
  const std::vector<double> slow = Sine(1, n);   // cut-off 6 Hz
  const std::vector<double> fast = Sine(30, n);
  const std::vector<double> slow_out = ButterworthFiltFilt(slow, 6, 100);
  const std::vector<double> fast_out = ButterworthFiltFilt(fast, 6, 100);
  double worst = 0;
  for (int i = 100; i < n - 100; ++i) worst = std::max(worst, std::abs(slow_out[i] - slow[i]));
  EXPECT_LT(worst, 0.01);  // zero phase: no lag, gain ~1
  EXPECT_LT(Rms(fast_out, 100, n - 100), 0.01 * Rms(fast, 100, n - 100));
  const std::vector<double> dc = ButterworthFiltFilt(std::vector<double>(50, 3.5), 6, 100);
  for (double v : dc) EXPECT_NEAR(v, 3.5, 1e-9);  // steady-state start: no transient
}

TEST(Butterworth, RunsAreFilteredSeparatelyAndGapsStay) {
  std::vector<double> x = Sine(1, 60);
  MarkerTake take = Series(x);
  take.positions[30][0] = MarkerTake::Missing();
  ASSERT_TRUE(LowpassButterworth(&take, 10).ok());
  EXPECT_FALSE(take.IsVisible(30, 0));
  EXPECT_TRUE(take.IsVisible(29, 0));
  EXPECT_NEAR(take.positions[29][0].y(), 2 * take.positions[29][0].x(), 1e-9);
}

TEST(Butterworth, CutoffAtNyquistIsRefused) {
  MarkerTake take = Series({1, 2, 3});
  EXPECT_FALSE(LowpassButterworth(&take, 50).ok());
  EXPECT_FALSE(LowpassButterworth(&take, 0).ok());
}

TEST(FillGaps, CubicOverShortGapsOnlyAndMarked) {
  std::vector<double> x;
  for (int i = 0; i < 40; ++i) x.push_back(0.01 * i * i);  // smooth, curved
  MarkerTake take = Series(x);
  for (int f : {0, 10, 11, 12, 20, 21, 22, 23, 24, 39}) take.positions[f][0] = MarkerTake::Missing();
  const auto filled = FillGaps(&take, 3);
  for (int f : {10, 11, 12}) {
    ASSERT_TRUE(take.IsVisible(f, 0)) << f;
    EXPECT_TRUE(filled[f][0]);
    EXPECT_NEAR(take.positions[f][0].x(), x[f], 0.02) << f;
  }
  for (int f : {0, 20, 21, 22, 23, 24, 39}) {  // an end, a gap of 5 > 3, the other end
    EXPECT_FALSE(take.IsVisible(f, 0)) << f;
    EXPECT_FALSE(filled[f][0]);
  }
  EXPECT_FALSE(filled[13][0]);
}

}  // namespace
}  // namespace mocap
