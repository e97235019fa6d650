#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <random>

#include "common/formats/c3d_reader.h"
#include "server/export/filters.h"
#include "server/pipeline.h"
#include "tests/testing/synthetic_cameras.h"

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
  const std::vector<double> slow = Sine(1, n);  // cut-off 6 Hz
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
  for (int f : {0, 10, 11, 12, 20, 21, 22, 23, 24, 39})
    take.positions[f][0] = MarkerTake::Missing();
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

// ---- One-Euro (live --filter one-euro, export --one-euro) ----

constexpr double kRateHz = 120;

// Runs one filter over x(t) (metres, along x) sampled at kRateHz.
std::vector<double> OneEuroSeries(const MarkerOneEuroOptions& options, int n,
                                  const std::function<double(int)>& x) {
  MarkerOneEuroFilter filter(options);
  std::vector<double> out;
  for (int i = 0; i < n; ++i) out.push_back(filter.Filter({x(i), 0.2, 1.0}, i / kRateHz).x());
  return out;
}

double StdDev(const std::vector<double>& x) {
  double mean = 0, squares = 0;
  for (double v : x) mean += v / x.size();
  for (double v : x) squares += (v - mean) * (v - mean);
  return std::sqrt(squares / (x.size() - 1));
}

TEST(OneEuro, AConstantStaysExact) {
  MarkerOneEuroFilter filter;
  const Eigen::Vector3d p(0.123456789, -1.5, 2.25);
  for (int i = 0; i < 500; ++i) ASSERT_EQ(filter.Filter(p, i / kRateHz), p) << i;
}

TEST(OneEuro, AStepConvergesWithoutOvershoot) {
  const std::vector<double> y =
      OneEuroSeries(MarkerOneEuroOptions{}, 240, [](int i) { return i < 60 ? 0.0 : 0.1; });
  for (int i = 61; i < 240; ++i) {
    EXPECT_GE(y[i], y[i - 1]) << i;
    EXPECT_LE(y[i], 0.1 + 1e-12) << i;
  }
  EXPECT_NEAR(y.back(), 0.1, 1e-4);  // 1.5 s after the step
  EXPECT_LT(y[60], 0.1);             // but it is filtered: not a copy of the input
}

TEST(OneEuro, JitterOfAStillMarkerShrinks) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, 0.001);  // 1 mm
  std::vector<double> raw(1200);
  for (double& v : raw) v = 0.5 + noise(rng);
  const std::vector<double> y =
      OneEuroSeries(MarkerOneEuroOptions{}, 1200, [&](int i) { return raw[i]; });
  const std::vector<double> raw_tail(raw.begin() + 120, raw.end()),
      y_tail(y.begin() + 120, y.end());
  EXPECT_LT(StdDev(y_tail), 0.5 * StdDev(raw_tail));
  std::cout << "still marker, 1 mm jitter: std " << StdDev(raw_tail) * 1e3 << " mm raw, "
            << StdDev(y_tail) * 1e3 << " mm filtered (defaults)\n";
}

// A ramp at v: a first-order low-pass lags by v / (2 pi cutoff) in steady state; with beta the
// cut-off rises to min_cutoff + beta * v, so the lag is bounded by that, and below beta = 0's.
TEST(OneEuro, RampLagIsBoundedWithBeta) {
  const double v_m_s = 1.0;
  auto ramp = [&](int i) { return v_m_s * i / kRateHz; };
  const int n = 600;
  const double lag_beta = ramp(n - 1) - OneEuroSeries({1.0, 10.0, 1.0}, n, ramp).back();
  const double lag_plain = ramp(n - 1) - OneEuroSeries({1.0, 0.0, 1.0}, n, ramp).back();
  const double bound = v_m_s / (2 * M_PI * (1.0 + 10.0 * v_m_s));
  EXPECT_GT(lag_beta, 0);
  EXPECT_LT(lag_beta, 1.02 * bound);
  EXPECT_NEAR(lag_plain, v_m_s / (2 * M_PI * 1.0), 0.01 * v_m_s / (2 * M_PI));
  EXPECT_LT(lag_beta, lag_plain / 5);
}

TEST(OneEuro, AMissingMarkerResetsItsFilter) {
  LiveMarkerFilter live(MarkerOneEuroOptions{});
  auto frame = [](int64_t t_ns, std::optional<Eigen::Vector3d> p) {
    Frame3D f;
    f.t_ns = t_ns;
    f.markers.resize(2);
    f.markers[0].position_m = p;
    f.markers[1].position_m = Eigen::Vector3d(1, 2, 3);
    return f;
  };
  const int64_t period_ns = 8'333'333;
  for (int i = 0; i < 10; ++i) {
    Frame3D f = frame(i * period_ns, Eigen::Vector3d(0.001 * (i % 2), 0, 0));
    live.Apply(&f, f.t_ns);
    if (i > 0) {
      EXPECT_LT(f.markers[0].position_m->x(), 0.001) << "filtered";
    }
  }
  Frame3D gap = frame(10 * period_ns, std::nullopt);
  live.Apply(&gap, gap.t_ns);
  EXPECT_FALSE(gap.markers[0].position_m.has_value());  // missing stays missing
  EXPECT_EQ(*gap.markers[1].position_m, Eigen::Vector3d(1, 2, 3));
  Frame3D back = frame(11 * period_ns, Eigen::Vector3d(0.5, 0, 0));
  live.Apply(&back, back.t_ns);
  EXPECT_EQ(*back.markers[0].position_m, Eigen::Vector3d(0.5, 0, 0));  // restarts: no pull back
}

TEST(OneEuro, TakeFilterKeepsGapsAndIsTheSameInMillimetres) {
  std::vector<double> x = Sine(2, 200);
  MarkerTake metres = Series(x);
  metres.units = LengthUnit::kMetre;
  metres.positions[50][0] = MarkerTake::Missing();
  MarkerTake millimetres = metres;
  millimetres.units = LengthUnit::kMillimetre;
  for (auto& row : millimetres.positions) row[0] *= 1000;
  const MarkerOneEuroOptions options{1.0, 5.0, 1.0};
  ASSERT_TRUE(OneEuroTake(&metres, options).ok());
  ASSERT_TRUE(OneEuroTake(&millimetres, options).ok());
  EXPECT_FALSE(metres.IsVisible(50, 0));
  EXPECT_EQ(metres.positions[51][0], Series(x).positions[51][0]);  // restarted after the gap
  for (int f = 0; f < 200; ++f) {
    if (f == 50) continue;
    EXPECT_NEAR(millimetres.positions[f][0].x(), 1000 * metres.positions[f][0].x(), 1e-9) << f;
  }
  EXPECT_GT(std::abs(metres.positions[40][0].x() - x[40]), 1e-3);  // it did filter
  MarkerTake no_rate = Series(x);
  no_rate.frame_rate_hz = 0;
  EXPECT_FALSE(OneEuroTake(&no_rate, options).ok());
}

TEST(OneEuro, ParsesTheFlags) {
  auto live = ParseLiveFilter("one-euro:1.5,20");
  ASSERT_TRUE(live.ok()) << live.error();
  ASSERT_TRUE(live->has_value());
  EXPECT_EQ((*live)->min_cutoff_hz, 1.5);
  EXPECT_EQ((*live)->beta, 20);
  auto defaults = ParseLiveFilter("one-euro");
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ((*defaults)->min_cutoff_hz, MarkerOneEuroOptions{}.min_cutoff_hz);
  auto none = ParseLiveFilter("none");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->has_value());
  for (const char* bad : {"kalman", "one-euro:", "one-euro:1", "one-euro:0,1", "one-euro:1,-1",
                          "one-euro:a,b", "one-euro:1,2x"}) {
    EXPECT_FALSE(ParseLiveFilter(bad).ok()) << bad;
  }
  EXPECT_NE(ParseOneEuroParameters("1").error().find("MIN_CUTOFF,BETA"), std::string::npos);
}

// The pipeline with --filter one-euro: a still marker seen with pixel jitter by two cameras is
// published (the frame callback, LatestFrame) with less jitter than without the filter.
std::vector<double> LiveX(std::optional<MarkerOneEuroOptions> filter) {
  PipelineOptions options;
  options.sync.mode = SyncMode::kSequence;
  options.sync.frame_period_ns = 10'000'000;
  options.sync.expect_cameras = 2;
  options.live_filter = filter;
  Pipeline pipeline(options);
  std::vector<double> x_m;
  pipeline.SetFrameCallback([&x_m](const Frame3D& frame) {
    if (!frame.markers.empty() && frame.markers[0].position_m) {
      x_m.push_back(frame.markers[0].position_m->x());
    }
  });
  pipeline.Start();
  const std::vector<Camera> cams = {testing::LookAtCamera({5, 0, 2}, {0, 0, 1}),
                                    testing::LookAtCamera({0, 5, 2}, {0, 0, 1})};
  MarkerSet set;
  set.names = {"M"};
  pipeline.Push(Pipeline::MarkerSetDefined{set});
  for (int s = 0; s < 2; ++s)
    pipeline.Push(Pipeline::CameraJoined{s, "cam" + std::to_string(s), cams[s]});
  std::mt19937 rng(3);
  std::normal_distribution<double> jitter_px(0, 0.3);
  for (uint64_t seq = 0; seq < 300; ++seq) {
    for (int s = 0; s < 2; ++s) {
      protocol::Frame2D frame;
      frame.camera_id = static_cast<uint32_t>(s);
      frame.sequence = seq;
      frame.capture_t_ns = static_cast<int64_t>(seq) * 10'000'000;
      const auto px = cams[s].ProjectToPixel({0.1, 0.05, 1});
      frame.points.push_back({0, static_cast<float>(px->x() + jitter_px(rng)),
                              static_cast<float>(px->y() + jitter_px(rng)), 5.f});
      while (!pipeline.Push(Pipeline::FrameArrived{s, frame, 0, SteadyNowNs()})) {
      }
    }
  }
  pipeline.Stop();
  return x_m;
}

TEST(OneEuro, LivePipelinePublishesFilteredFrames) {
  const std::vector<double> raw = LiveX(std::nullopt);
  const std::vector<double> filtered = LiveX(MarkerOneEuroOptions{});
  ASSERT_GT(raw.size(), 250u);
  ASSERT_GT(filtered.size(), 250u);
  const std::vector<double> raw_tail(raw.begin() + 50, raw.end());
  const std::vector<double> filtered_tail(filtered.begin() + 50, filtered.end());
  EXPECT_LT(StdDev(filtered_tail), 0.6 * StdDev(raw_tail));
  std::cout << "live, 0.3 px jitter: x std " << StdDev(raw_tail) * 1e3 << " mm raw, "
            << StdDev(filtered_tail) * 1e3 << " mm with --filter one-euro\n";
}

// What the defaults cost and give on real motion: the CMU walk's ground truth with Gaussian noise
// (per axis) added, RMS distance to the truth before and after (printed for docs/takes.md).
TEST(OneEuro, CmuWalkWithNoise) {
  auto truth = ReadC3dFile(MOCAP_SOURCE_DIR "/data/takes/07_01.c3d");
  ASSERT_TRUE(truth.ok()) << truth.error();
  auto rms_mm = [&](const MarkerTake& t) {
    double sum = 0;
    int n = 0;
    for (int f = 0; f < t.frame_count(); ++f) {
      for (int m = 0; m < t.marker_count(); ++m) {
        if (!truth->IsVisible(f, m)) continue;
        sum += (t.positions[f][m] - truth->positions[f][m]).squaredNorm();
        ++n;
      }
    }
    return std::sqrt(sum / n);
  };
  for (double sigma_mm : {0.5, 2.0, 3.7}) {
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0, sigma_mm);
    MarkerTake noisy = *truth;
    for (auto& row : noisy.positions) {
      for (auto& p : row) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    }
    MarkerTake filtered = noisy;
    ASSERT_TRUE(OneEuroTake(&filtered, MarkerOneEuroOptions{}).ok());
    std::cout << "CMU walk + " << sigma_mm << " mm noise: RMS " << rms_mm(noisy) << " mm raw, "
              << rms_mm(filtered) << " mm One-Euro (defaults)\n";
    if (sigma_mm > 3) {
      EXPECT_LT(rms_mm(filtered), rms_mm(noisy));
    }
    EXPECT_LT(rms_mm(filtered), 2 * rms_mm(noisy));
  }
}

}  // namespace
}  // namespace mocap
