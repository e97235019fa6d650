// mocap-bench-tracker: our concentric-search tracker and full-frame detector against stock OpenCV
// (threshold + findContours + moments, threshold + connectedComponentsWithStats, one thread) and
// against the memory floor (one vectorized read of every pixel), on the same frames.
//
// Frames: for each size and marker count, one pool of PoolFrames() pre-rendered frames shared by
// every contender: anti-aliased discs (RenderDisc) on black, radius 3 px at 640 px width scaled
// with the width (+-25% per marker), each disc moving on its own circle (radius 6 px at 640 px
// width, one turn per pool) so that the sequence loops seamlessly and the tracker tracks frame to
// frame. Disc centres are placed so that discs never touch (no merges). Threshold: AutoThreshold
// of the first frame (8 on clean black), the same level for every contender.
//
// Names: BM_<Contender>/<W>x<H>/<markers>, BM_FrameRead/<W>x<H>. Counters: fps (frames per
// second, one core), found (markers tracked / blobs found per frame, a correctness check).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "common/synth/disc_renderer.h"
#include "client/tracking/blob_detector.h"
#include "client/tracking/marker_tracker.h"
#include "client/tracking/threshold.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace mocap {
namespace {

// Frames per pool (32, or MOCAP_BENCH_POOL_FRAMES): 32 frames of 1920x1080 do not fit in cache.
int PoolFrames() {
  static const int frames = [] {
    const char* env = std::getenv("MOCAP_BENCH_POOL_FRAMES");
    return env != nullptr ? std::max(1, std::atoi(env)) : 32;
  }();
  return frames;
}

struct FramePool {
  std::vector<cv::Mat> frames;
  std::vector<std::vector<Eigen::Vector2d>> centres;  // per frame, per marker
  uint8_t threshold = 0;
};

std::vector<Eigen::Vector2d> PlaceOrbits(cv::Size size, int count, double keep_out, double margin,
                                         std::mt19937* rng) {
  std::uniform_real_distribution<double> ux(margin, size.width - margin);
  std::uniform_real_distribution<double> uy(margin, size.height - margin);
  std::vector<Eigen::Vector2d> orbits;
  for (int attempts = 0; static_cast<int>(orbits.size()) < count && attempts < 1000000;
       ++attempts) {
    const Eigen::Vector2d c(ux(*rng), uy(*rng));
    bool free = true;
    for (const auto& o : orbits) free = free && (o - c).norm() >= keep_out;
    if (free) orbits.push_back(c);
  }
  return orbits;
}

FramePool RenderPool(cv::Size size, int count) {
  const double scale = size.width / 640.0;
  const double base_radius = 3 * scale, orbit_radius = 6 * scale;
  std::mt19937 rng(1234 + size.width + count);
  std::uniform_real_distribution<double> radius_factor(0.75, 1.25), phase(0, 2 * M_PI);
  const double keep_out = 2 * (orbit_radius + 1.25 * base_radius) + 4;
  const auto orbits =
      PlaceOrbits(size, count, keep_out, orbit_radius + 1.25 * base_radius + 3, &rng);
  std::vector<double> radii, phases;
  for (size_t i = 0; i < orbits.size(); ++i) {
    radii.push_back(base_radius * radius_factor(rng));
    phases.push_back(phase(rng));
  }
  FramePool pool;
  for (int f = 0; f < PoolFrames(); ++f) {
    cv::Mat frame(size, CV_8UC1, cv::Scalar(0));
    std::vector<Eigen::Vector2d> centres;
    for (size_t i = 0; i < orbits.size(); ++i) {
      const double a = phases[i] + 2 * M_PI * f / PoolFrames();
      centres.push_back(orbits[i] + orbit_radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
      RenderDisc(&frame, centres.back(), radii[i]);
    }
    pool.frames.push_back(frame);
    pool.centres.push_back(centres);
  }
  pool.threshold = AutoThreshold(pool.frames[0]);
  return pool;
}

// The one shared pool per (size, markers), rendered on first use.
const FramePool& Pool(cv::Size size, int count) {
  static std::map<std::tuple<int, int, int>, std::unique_ptr<FramePool>> pools;
  auto& pool = pools[{size.width, size.height, count}];
  if (!pool) pool = std::make_unique<FramePool>(RenderPool(size, count));
  return *pool;
}

void SetCounters(benchmark::State& state, double found_total) {
  state.counters["fps"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["found"] = found_total / std::max<double>(1, double(state.iterations()));
}

void TrackerConcentric(benchmark::State& state, cv::Size size, int count) {
  const FramePool& pool = Pool(size, count);
  MarkerTracker tracker({}, pool.threshold);
  std::vector<MarkerTracker::NamedPosition> initial;
  for (const auto& c : pool.centres[0]) initial.push_back({"m", c});
  tracker.Initialize(pool.frames[0], initial);
  double found = 0;
  int f = 1 % PoolFrames();
  for (auto _ : state) {
    tracker.Track(pool.frames[f]);
    found += tracker.NumTracked();
    f = (f + 1) % PoolFrames();
  }
  SetCounters(state, found);
}

void FullFrameDetector(benchmark::State& state, cv::Size size, int count) {
  const FramePool& pool = Pool(size, count);
  BlobDetector detector;
  double found = 0;
  int f = 0;
  for (auto _ : state) {
    found += double(detector.Detect(pool.frames[f], pool.threshold).size());
    f = (f + 1) % PoolFrames();
  }
  SetCounters(state, found);
}

void OpenCVFindContours(benchmark::State& state, cv::Size size, int count) {
  const FramePool& pool = Pool(size, count);
  cv::Mat binary;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Point2d> centroids;
  double found = 0;
  int f = 0;
  for (auto _ : state) {
    cv::threshold(pool.frames[f], binary, pool.threshold, 255, cv::THRESH_BINARY);
    cv::findContours(binary, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    centroids.clear();
    for (const auto& contour : contours) {
      const cv::Moments m = cv::moments(contour);
      if (m.m00 > 0) centroids.emplace_back(m.m10 / m.m00, m.m01 / m.m00);
    }
    benchmark::DoNotOptimize(centroids.data());
    found += double(centroids.size());
    f = (f + 1) % PoolFrames();
  }
  SetCounters(state, found);
}

void OpenCVConnectedComponents(benchmark::State& state, cv::Size size, int count) {
  const FramePool& pool = Pool(size, count);
  cv::Mat binary, labels, stats, centroids;
  double found = 0;
  int f = 0;
  for (auto _ : state) {
    cv::threshold(pool.frames[f], binary, pool.threshold, 255, cv::THRESH_BINARY);
    found += cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S) - 1;
    benchmark::DoNotOptimize(centroids.data);
    f = (f + 1) % PoolFrames();
  }
  SetCounters(state, found);
}

// Maximum grey level of a frame: one SSE2 pass over every byte (the memory floor).
uint8_t FrameMax(const cv::Mat& frame) {
  uint8_t result = 0;
  for (int y = 0; y < frame.rows; ++y) {
    const uint8_t* row = frame.ptr<uint8_t>(y);
    int x = 0;
#ifdef __SSE2__
    __m128i m0 = _mm_setzero_si128(), m1 = m0, m2 = m0, m3 = m0;
    for (; x + 64 <= frame.cols; x += 64) {
      const auto* p = reinterpret_cast<const __m128i*>(row + x);
      m0 = _mm_max_epu8(m0, _mm_loadu_si128(p));
      m1 = _mm_max_epu8(m1, _mm_loadu_si128(p + 1));
      m2 = _mm_max_epu8(m2, _mm_loadu_si128(p + 2));
      m3 = _mm_max_epu8(m3, _mm_loadu_si128(p + 3));
    }
    alignas(16) uint8_t lanes[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(lanes),
                    _mm_max_epu8(_mm_max_epu8(m0, m1), _mm_max_epu8(m2, m3)));
    for (const uint8_t v : lanes) result = std::max(result, v);
#endif
    for (; x < frame.cols; ++x) result = std::max(result, row[x]);
  }
  return result;
}

void FrameRead(benchmark::State& state, cv::Size size) {
  const FramePool& pool = Pool(size, 41);
  int f = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(FrameMax(pool.frames[f]));
    f = (f + 1) % PoolFrames();
  }
  SetCounters(state, 0);
}

void RegisterAll() {
  const std::vector<cv::Size> sizes = {{320, 240}, {640, 480}, {1280, 720}, {1920, 1080}};
  const std::vector<int> counts = {10, 41, 100};
  using Contender = void (*)(benchmark::State&, cv::Size, int);
  const std::vector<std::pair<const char*, Contender>> contenders = {
      {"BM_TrackerConcentric", TrackerConcentric},
      {"BM_FullFrameDetector", FullFrameDetector},
      {"BM_OpenCVFindContours", OpenCVFindContours},
      {"BM_OpenCVConnectedComponents", OpenCVConnectedComponents}};
  for (const cv::Size size : sizes) {
    const std::string wh = std::to_string(size.width) + "x" + std::to_string(size.height);
    benchmark::RegisterBenchmark(("BM_FrameRead/" + wh).c_str(), FrameRead, size);
    for (const int count : counts) {
      for (const auto& [name, fn] : contenders) {
        benchmark::RegisterBenchmark(
            (std::string(name) + "/" + wh + "/" + std::to_string(count)).c_str(), fn, size, count);
      }
    }
  }
}

}  // namespace
}  // namespace mocap

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  mocap::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
