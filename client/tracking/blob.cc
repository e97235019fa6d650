#include "client/tracking/blob.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/util/check.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace mocap {

double Blob::FillRatio() const {
  return static_cast<double>(area_px) / (static_cast<double>(BoxWidth()) * BoxHeight());
}

double Blob::Aspect() const {
  const int w = BoxWidth(), h = BoxHeight();
  return static_cast<double>(std::max(w, h)) / std::min(w, h);
}

void VisitMap::Resize(int width, int height) {
  MOCAP_CHECK(width > 0 && height > 0);
  if (width == width_ && height == height_) return;
  width_ = width;
  height_ = height;
  stamps_.assign(static_cast<size_t>(width) * height, 0);
  rows_.resize(height);
  for (int y = 0; y < height; ++y) rows_[y] = stamps_.data() + static_cast<size_t>(y) * width;
  base_ = next_ = 0;
}

void VisitMap::BeginFrame() {
  // Leave room for a frame of up to 2^24 blobs before the stamps would wrap.
  if (next_ > std::numeric_limits<uint32_t>::max() - (1u << 24)) {
    std::fill(stamps_.begin(), stamps_.end(), 0u);
    next_ = 0;
  }
  base_ = next_;
}

uint32_t VisitMap::NewStamp() { return ++next_; }

namespace {

// Pushes one seed per not-yet-visited foreground run of row y that overlaps [a, b].
inline void PushRuns(const uint8_t* row, uint8_t threshold, const VisitMap& visits, int a, int b,
                     int y, std::vector<Eigen::Vector2i>* seeds) {
  for (int x = a; x <= b; ++x) {
    if (row[x] <= threshold) continue;
    if (!visits.Visited(x, y)) seeds->emplace_back(x, y);
    while (x <= b && row[x] > threshold) ++x;  // runs are labelled whole: one check per run
  }
}

}  // namespace

Blob FloodFillBlob(const cv::Mat& grey, uint8_t threshold, int seed_x, int seed_y, VisitMap* visits,
                   BlobScratch* scratch) {
  const int width = grey.cols, height = grey.rows;
  const uint32_t stamp = visits->NewStamp();
  int64_t area = 0, mass = 0, mass_x = 0, mass_y = 0;
  int min_x = seed_x, max_x = seed_x, min_y = seed_y, max_y = seed_y;
  auto& seeds = scratch->seeds;
  seeds.clear();
  seeds.emplace_back(seed_x, seed_y);
  while (!seeds.empty()) {
    const Eigen::Vector2i seed = seeds.back();
    seeds.pop_back();
    const int y = seed.y();
    const uint8_t* row = grey.ptr<uint8_t>(y);
    if (row[seed.x()] <= threshold || visits->Visited(seed.x(), y)) continue;
    int xl = seed.x(), xr = seed.x();
    while (xl > 0 && row[xl - 1] > threshold) --xl;
    while (xr + 1 < width && row[xr + 1] > threshold) ++xr;
    uint32_t* stamps = visits->Row(y);
    int64_t span_mass = 0, span_mass_x = 0;
    for (int x = xl; x <= xr; ++x) {
      const int w = row[x] - threshold;
      span_mass += w;
      span_mass_x += static_cast<int64_t>(w) * x;
      stamps[x] = stamp;
    }
    area += xr - xl + 1;
    mass += span_mass;
    mass_x += span_mass_x;
    mass_y += span_mass * y;
    min_x = std::min(min_x, xl);
    max_x = std::max(max_x, xr);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
    const int a = std::max(xl - 1, 0), b = std::min(xr + 1, width - 1);
    if (y > 0) PushRuns(grey.ptr<uint8_t>(y - 1), threshold, *visits, a, b, y - 1, &seeds);
    if (y + 1 < height) PushRuns(grey.ptr<uint8_t>(y + 1), threshold, *visits, a, b, y + 1, &seeds);
  }
  Blob blob;
  blob.area_px = static_cast<int>(area);
  blob.mass = mass;
  blob.centroid_px =
      Eigen::Vector2d(static_cast<double>(mass_x) / mass, static_cast<double>(mass_y) / mass);
  blob.min_x = min_x;
  blob.max_x = max_x;
  blob.min_y = min_y;
  blob.max_y = max_y;
  blob.touches_border = min_x == 0 || min_y == 0 || max_x == width - 1 || max_y == height - 1;
  return blob;
}

std::optional<Eigen::Vector2i> RingSearch(const cv::Mat& grey, uint8_t threshold,
                                          const Eigen::Vector2d& centre_px, int max_radius,
                                          const VisitMap* visits,
                                          const std::vector<char>* skip_claimed) {
  const int width = grey.cols, height = grey.rows;
  if (!std::isfinite(centre_px.x()) || !std::isfinite(centre_px.y())) return std::nullopt;
  if (centre_px.x() < -max_radius - 1 || centre_px.y() < -max_radius - 1 ||
      centre_px.x() > width + max_radius || centre_px.y() > height + max_radius) {
    return std::nullopt;
  }
  const int cx = static_cast<int>(std::lround(centre_px.x()));
  const int cy = static_cast<int>(std::lround(centre_px.y()));
  std::optional<Eigen::Vector2i> best;
  double best_d2 = 0;
  auto consider = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    if (grey.ptr<uint8_t>(y)[x] <= threshold) return;
    if (skip_claimed != nullptr && visits->Visited(x, y) &&
        (*skip_claimed)[visits->BlobIndex(x, y)]) {
      return;
    }
    const double d2 =
        (x - centre_px.x()) * (x - centre_px.x()) + (y - centre_px.y()) * (y - centre_px.y());
    if (!best || d2 < best_d2) {
      best = Eigen::Vector2i(x, y);
      best_d2 = d2;
    }
  };
  consider(cx, cy);
  for (int r = 1; r <= max_radius && !best; ++r) {
    const int x0 = std::max(cx - r, 0), x1 = std::min(cx + r, width - 1);
    for (int x = x0; x <= x1; ++x) {
      consider(x, cy - r);
      consider(x, cy + r);
    }
    const int y0 = std::max(cy - r + 1, 0), y1 = std::min(cy + r - 1, height - 1);
    for (int y = y0; y <= y1; ++y) {
      consider(cx - r, y);
      consider(cx + r, y);
    }
    if (cx - r < 0 && cy - r < 0 && cx + r >= width && cy + r >= height) break;  // ring past image
  }
  return best;
}

int FindFirstAbove(const uint8_t* row, int n, uint8_t threshold) {
  int i = 0;
#ifdef __SSE2__
  const __m128i level = _mm_set1_epi8(static_cast<char>(threshold));
  auto none_above = [&](__m128i v) {  // max(v, level) == level in every byte
    return _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, level), level)) == 0xFFFF;
  };
  for (; i + 64 <= n; i += 64) {
    const auto* p = reinterpret_cast<const __m128i*>(row + i);
    const __m128i m = _mm_max_epu8(_mm_max_epu8(_mm_loadu_si128(p), _mm_loadu_si128(p + 1)),
                                   _mm_max_epu8(_mm_loadu_si128(p + 2), _mm_loadu_si128(p + 3)));
    if (!none_above(m)) break;  // the 16-byte loop below finds it within these 64 bytes
  }
  for (; i + 16 <= n; i += 16) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + i));
    const int below = _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, level), level));
    if (below != 0xFFFF) return i + __builtin_ctz(~below & 0xFFFF);
  }
#endif
  for (; i < n; ++i) {
    if (row[i] > threshold) return i;
  }
  return -1;
}

}  // namespace mocap
