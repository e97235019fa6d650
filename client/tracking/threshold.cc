#include "client/tracking/threshold.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/util/check.h"

namespace mocap {
namespace {

// Grey level at or below which lies at least half of the histogram's count.
int HistogramMedian(const std::array<int64_t, 256>& histogram, int64_t count) {
  int64_t seen = 0;
  for (int level = 0; level < 256; ++level) {
    seen += histogram[level];
    if (2 * seen >= count) return level;
  }
  return 255;
}

}  // namespace

uint8_t AutoThreshold(const cv::Mat& grey, const AutoThresholdOptions& options) {
  MOCAP_CHECK(grey.type() == CV_8UC1 && !grey.empty());
  const int step = std::max(1, options.step);
  std::array<int64_t, 256> histogram{};
  int64_t count = 0;
  for (int y = step / 2; y < grey.rows; y += step) {
    const uint8_t* row = grey.ptr<uint8_t>(y);
    for (int x = step / 2; x < grey.cols; x += step) ++histogram[row[x]];
  }
  for (const int64_t n : histogram) count += n;
  if (count == 0) return static_cast<uint8_t>(options.min_level);
  const int median = HistogramMedian(histogram, count);
  std::array<int64_t, 256> deviations{};
  for (int level = 0; level < 256; ++level)
    deviations[std::abs(level - median)] += histogram[level];
  const double sigma = 1.4826 * HistogramMedian(deviations, count);
  const double margin = std::max(options.noise_sigmas * sigma, double(options.min_margin));
  const double level =
      std::clamp(median + margin, double(options.min_level), double(options.max_level));
  return static_cast<uint8_t>(std::lround(level));
}

}  // namespace mocap
