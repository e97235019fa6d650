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

// One flood fill: a run-based sweep. Each filled run continues into the first unvisited run it
// touches on the next row (same direction); other runs touched are pushed as seeds, as are runs
// touched by the part of a run that overhangs its predecessor. For compact blobs this reads each
// pixel about once, with no per-pixel stack traffic.
class RunFill {
 public:
  RunFill(const cv::Mat& grey, uint8_t threshold, VisitMap* visits, BlobScratch* scratch)
      : grey_(grey),
        threshold_(threshold),
        visits_(visits),
        seeds_(scratch->seeds),
        stamp_(visits->NewStamp()) {}

  Blob Run(int seed_x, int seed_y) {
    min_x_ = max_x_ = seed_x;
    min_y_ = max_y_ = seed_y;
    seeds_.clear();
    seeds_.emplace_back(seed_x, seed_y);
    while (!seeds_.empty()) {
      const Eigen::Vector2i seed = seeds_.back();
      seeds_.pop_back();
      if (visits_->Visited(seed.x(), seed.y())) continue;  // seeds are foreground
      int l, r;
      FillRun(seed.x(), seed.y(), &l, &r);
      Sweep(seed.y(), l, r, -1);
      Sweep(seed.y(), l, r, +1);
    }
    return MakeBlob();
  }

 private:
  const uint8_t* Row(int y) const { return grey_.ptr<uint8_t>(y); }

  // Labels the whole foreground run through (x, y) (foreground, unvisited); returns its ends.
  void FillRun(int x, int y, int* l, int* r) {
    const uint8_t* row = Row(y);
    const int width = grey_.cols;
    int start = x;
    while (start > 0 && row[start - 1] > threshold_) --start;
    uint32_t* stamps = visits_->Row(y);
    int64_t row_mass = 0, row_mass_x = 0;
    int end = start;
    for (; end < width && row[end] > threshold_; ++end) {
      const int w = row[end] - threshold_;
      row_mass += w;
      row_mass_x += static_cast<int64_t>(w) * end;
      stamps[end] = stamp_;
    }
    *l = start;
    *r = end - 1;
    area_ += end - start;
    mass_ += row_mass;
    mass_x_ += row_mass_x;
    mass_y_ += row_mass * y;
    min_x_ = std::min(min_x_, start);
    max_x_ = std::max(max_x_, end - 1);
    min_y_ = std::min(min_y_, y);
    max_y_ = std::max(max_y_, y);
  }

  // Unvisited runs of row y starting in [a, b]: fills the first (when `fill_first`, reporting its
  // ends and returning true) and pushes the others as seeds.
  bool ScanRow(int y, int a, int b, bool fill_first, int* l, int* r) {
    const uint8_t* row = Row(y);
    bool filled = false;
    for (int x = std::max(a, 0); x <= b && x < grey_.cols; ++x) {
      if (row[x] <= threshold_) continue;
      if (!visits_->Visited(x, y)) {  // runs are labelled whole: one check per run
        if (fill_first && !filled) {
          FillRun(x, y, l, r);
          filled = true;
          x = *r + 1;
          continue;
        }
        seeds_.emplace_back(x, y);
      }
      while (x <= b && row[x] > threshold_) ++x;
    }
    return filled;
  }

  void Sweep(int y, int l, int r, int dy) {
    int unused_l, unused_r;
    for (int next = y + dy; next >= 0 && next < grey_.rows; y = next, next += dy) {
      int nl, nr;
      if (!ScanRow(next, l - 1, r + 1, true, &nl, &nr)) return;
      if (nl < l) ScanRow(y, nl - 1, l - 2, false, &unused_l, &unused_r);
      if (nr > r) ScanRow(y, r + 2, nr + 1, false, &unused_l, &unused_r);
      l = nl;
      r = nr;
    }
  }

  Blob MakeBlob() const {
    Blob blob;
    blob.area_px = static_cast<int>(area_);
    blob.mass = mass_;
    blob.centroid_px =
        Eigen::Vector2d(static_cast<double>(mass_x_) / mass_, static_cast<double>(mass_y_) / mass_);
    RefineCentroid(&blob);
    blob.min_x = min_x_;
    blob.max_x = max_x_;
    blob.min_y = min_y_;
    blob.max_y = max_y_;
    blob.touches_border =
        min_x_ == 0 || min_y_ == 0 || max_x_ == grey_.cols - 1 || max_y_ == grey_.rows - 1;
    return blob;
  }

  // The centroid again over the blob and its 1-pixel ring, weighted by grey minus the ring's
  // darkest level: the dim edge pixels below the threshold carry the sub-pixel position of a
  // small marker too (a 2-pixel disc has half its light there). Ring pixels above the threshold
  // belong to another blob and are left out. Only for small blobs (markers, not lamps).
  void RefineCentroid(Blob* blob) const {
    constexpr int64_t kMaxRefinedArea = 400;
    if (area_ > kMaxRefinedArea) return;
    const int x0 = std::max(min_x_ - 1, 0), x1 = std::min(max_x_ + 1, grey_.cols - 1);
    const int y0 = std::max(min_y_ - 1, 0), y1 = std::min(max_y_ + 1, grey_.rows - 1);
    auto in_blob = [&](int x, int y) { return visits_->Row(y)[x] == stamp_; };
    int background = threshold_;
    for (int y = y0; y <= y1; ++y) {
      const uint8_t* row = Row(y);
      for (int x = x0; x <= x1; ++x)
        if (row[x] <= threshold_ && !in_blob(x, y)) background = std::min<int>(background, row[x]);
    }
    int64_t mass = 0, mass_x = 0, mass_y = 0;
    for (int y = y0; y <= y1; ++y) {
      const uint8_t* row = Row(y);
      for (int x = x0; x <= x1; ++x) {
        if (row[x] > threshold_ && !in_blob(x, y)) continue;
        const int w = std::max(0, row[x] - background);
        mass += w;
        mass_x += static_cast<int64_t>(w) * x;
        mass_y += static_cast<int64_t>(w) * y;
      }
    }
    if (mass > 0) {
      blob->centroid_px = Eigen::Vector2d(static_cast<double>(mass_x) / mass,
                                          static_cast<double>(mass_y) / mass);
    }
  }

  const cv::Mat& grey_;
  const uint8_t threshold_;
  VisitMap* visits_;
  std::vector<Eigen::Vector2i>& seeds_;
  const uint32_t stamp_;
  int64_t area_ = 0, mass_ = 0, mass_x_ = 0, mass_y_ = 0;
  int min_x_ = 0, max_x_ = 0, min_y_ = 0, max_y_ = 0;
};

}  // namespace

Blob FloodFillBlob(const cv::Mat& grey, uint8_t threshold, int seed_x, int seed_y, VisitMap* visits,
                   BlobScratch* scratch) {
  return RunFill(grey, threshold, visits, scratch).Run(seed_x, seed_y);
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
  for (; i + 128 <= n; i += 128) {
    const auto* p = reinterpret_cast<const __m128i*>(row + i);
    const __m128i a = _mm_max_epu8(_mm_max_epu8(_mm_loadu_si128(p), _mm_loadu_si128(p + 1)),
                                   _mm_max_epu8(_mm_loadu_si128(p + 2), _mm_loadu_si128(p + 3)));
    const __m128i b = _mm_max_epu8(_mm_max_epu8(_mm_loadu_si128(p + 4), _mm_loadu_si128(p + 5)),
                                   _mm_max_epu8(_mm_loadu_si128(p + 6), _mm_loadu_si128(p + 7)));
    if (!none_above(_mm_max_epu8(a, b))) break;  // found by the loops below, in these 128 bytes
  }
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
