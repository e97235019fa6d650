#include "client/tracking/blob.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/util/check.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif
#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif

namespace mocap {

double Blob::FillRatio() const {
  return static_cast<double>(area_px) / (static_cast<double>(BoxWidth()) * BoxHeight());
}

double Blob::Aspect() const {
  const int w = BoxWidth(), h = BoxHeight();
  return static_cast<double>(std::max(w, h)) / std::min(w, h);
}

void FrameBlobs::Clear() {
  blobs_.clear();
  shapes_.clear();
  rows_.clear();
  runs_.clear();
  std::fill(std::begin(grid_), std::end(grid_), 0);
  off_grid_ = false;
}

void FrameBlobs::MarkBox(const Blob& blob) {
  const int limit = kGridCells << kCellShift;
  if (blob.min_x < 0 || blob.min_y < 0 || blob.max_x >= limit || blob.max_y >= limit) {
    off_grid_ = true;
    return;
  }
  const int cx0 = blob.min_x >> kCellShift, cx1 = blob.max_x >> kCellShift;
  const uint64_t cells = (cx1 - cx0 == 63 ? ~uint64_t{0} : (uint64_t{2} << (cx1 - cx0)) - 1) << cx0;
  for (int cy = blob.min_y >> kCellShift; cy <= blob.max_y >> kCellShift; ++cy) grid_[cy] |= cells;
}

int FrameBlobs::Add(const Blob& blob, const std::vector<BlobRun>& runs) {
  Shape shape;
  shape.first_run = static_cast<int>(runs_.size());
  runs_.insert(runs_.end(), runs.begin(), runs.end());
  shape.end_run = static_cast<int>(runs_.size());
  blobs_.push_back(blob);
  shapes_.push_back(shape);
  MarkBox(blob);
  return size() - 1;
}

int FrameBlobs::AddRows(const Blob& blob, const uint64_t* rows) {
  MOCAP_CHECK(blob.BoxWidth() <= 64);
  Shape shape;
  shape.first_row = static_cast<int>(rows_.size());
  rows_.insert(rows_.end(), rows, rows + blob.BoxHeight());
  blobs_.push_back(blob);
  shapes_.push_back(shape);
  MarkBox(blob);
  return size() - 1;
}

bool FrameBlobs::Holds(int b, int x, int y) const {
  const Blob& blob = blobs_[b];
  if (x < blob.min_x || x > blob.max_x || y < blob.min_y || y > blob.max_y) return false;
  const Shape& shape = shapes_[b];
  if (shape.first_row >= 0)
    return (rows_[shape.first_row + y - blob.min_y] >> (x - blob.min_x)) & 1;
  // Every row of a blob has a run: row y's runs start at least (y - min_y) runs in.
  for (int r = shape.first_run + (y - blob.min_y); r < shape.end_run; ++r) {
    const BlobRun& run = runs_[r];
    if (run.y > y) break;
    if (run.y == y && x >= run.x0 && x <= run.x1) return true;
  }
  return false;
}

int FrameBlobs::Find(int x, int y) const {
  if (!off_grid_ && x >= 0 && y >= 0 && x < (kGridCells << kCellShift) &&
      y < (kGridCells << kCellShift) && !((grid_[y >> kCellShift] >> (x >> kCellShift)) & 1)) {
    return -1;  // in no blob's box
  }
  for (int b = 0; b < size(); ++b) {
    const Blob& blob = blobs_[b];
    // One branch per blob (bitwise &: the box tests are not predictable one by one).
    const bool in_box =
        (x >= blob.min_x) & (x <= blob.max_x) & (y >= blob.min_y) & (y <= blob.max_y);
    if (in_box && Holds(b, x, y)) return b;
  }
  return -1;
}

namespace {

constexpr int kMaxRefinedArea = 400;
// ScanRow asks for the row this far below its own: the scan's work between rows kept the hardware
// prefetcher from running far enough ahead (720p/41 detector, 32-frame pool: 35-43 -> 30-31 us in
// an A/B run; 4 and 16 rows did no better).
constexpr int kPrefetchRows = 8;

#if defined(__GNUC__) && defined(__x86_64__)
#define MOCAP_HAVE_AVX2 1
// Whether the processor has AVX2 (then also POPCNT): the 32-byte versions of the box sums, the
// window masks and the row scan's block masks are chosen at run time, once.
bool ProcessorHasAvx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
}
const bool kHaveAvx2 = ProcessorHasAvx2();

// Bit k set when byte k of v is above the level.
__attribute__((target("avx2"), always_inline)) inline uint64_t Above32(__m256i v, __m256i level) {
  return static_cast<uint32_t>(
      ~_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(v, level), level)));
}
#endif

// Bit k set when a byte of row[128 k, min(n, 128 k + 128)) is above the threshold (n <= 8192);
// a bit may also be set for a block without one (the last, partial block). Defined below.
uint64_t NonEmptyBlocks(
    const uint8_t* row, int n,
    uint8_t threshold);  // blobs up to this area get the background-weighted centroid

// Row primitives. `row` holds `cols` bytes; nothing at or past row[cols] is read.

#ifdef __SSE2__
alignas(16) constexpr uint8_t kKeep[32] = {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
                                           0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};

// All ones in bytes [0, k) of a block, zeros after; k in [0, 16].
inline __m128i KeepFirst(int k) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(kKeep + 16 - k));
}

inline __m128i Load16(const uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

// Bit i set when byte i > level.
inline uint32_t AboveMask(__m128i v, __m128i level) {
  return ~static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, level), level))) &
         0xFFFFu;
}

inline int64_t HorizontalSum64(__m128i v) {
  return _mm_cvtsi128_si64(v) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(v, v));
}

inline int HorizontalSum32(__m128i v) {
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0x4E));
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, 0xB1));
  return _mm_cvtsi128_si32(v);
}
#endif

// Bit i set when row[x + i] > threshold, for i < n <= 64 (x + n <= cols).
inline uint64_t AboveMask64(const uint8_t* row, int x, int n, int cols, uint8_t threshold) {
  uint64_t mask = 0;
  int i = 0;
#ifdef __SSE2__
  const __m128i level = _mm_set1_epi8(static_cast<char>(threshold));
  const int blocks = (n + 15) >> 4;
  if (x + 16 * blocks <= cols) {  // the common case: whole blocks, no bound checks
    for (int b = 0; b < blocks; ++b) {
      mask |= static_cast<uint64_t>(AboveMask(Load16(row + x + 16 * b), level)) << (16 * b);
    }
    return n < 64 ? mask & ((uint64_t{1} << n) - 1) : mask;
  }
  for (; i < n && x + i + 16 <= cols; i += 16) {
    mask |= static_cast<uint64_t>(AboveMask(Load16(row + x + i), level)) << i;
  }
#endif
  for (; i < n; ++i) mask |= static_cast<uint64_t>(row[x + i] > threshold) << i;
  return n < 64 ? mask & ((uint64_t{1} << n) - 1) : mask;
}

struct Sums {
  int64_t mass = 0, mass_x = 0;  // sum of w, sum of w * column; w = max(0, grey - level)
};

// Over row[x0, x0 + n).
Sums WeightedSums(const uint8_t* row, int x0, int n, int cols, uint8_t level) {
  Sums sums;
  int i = 0;
#ifdef __SSE2__
  const __m128i levels = _mm_set1_epi8(static_cast<char>(level)), zero = _mm_setzero_si128();
  const __m128i step = _mm_set1_epi16(16);
  while (i < n && x0 + i + 16 <= cols) {
    // Chunks of at most 2048 pixels: 16-bit offsets and 32-bit lanes cannot overflow.
    const int base = i, chunk_end = std::min(n, i + 2048);
    __m128i sad = zero, moment = zero;
    __m128i j_lo = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7);
    __m128i j_hi = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
    for (; i < chunk_end && x0 + i + 16 <= cols; i += 16) {
      __m128i w = _mm_subs_epu8(Load16(row + x0 + i), levels);
      if (chunk_end - i < 16) w = _mm_and_si128(w, KeepFirst(chunk_end - i));
      sad = _mm_add_epi64(sad, _mm_sad_epu8(w, zero));
      moment = _mm_add_epi32(moment, _mm_madd_epi16(_mm_unpacklo_epi8(w, zero), j_lo));
      moment = _mm_add_epi32(moment, _mm_madd_epi16(_mm_unpackhi_epi8(w, zero), j_hi));
      j_lo = _mm_add_epi16(j_lo, step);
      j_hi = _mm_add_epi16(j_hi, step);
    }
    const int64_t chunk_mass = HorizontalSum64(sad);
    sums.mass += chunk_mass;
    sums.mass_x += HorizontalSum32(moment) + chunk_mass * (x0 + base);
  }
#endif
  for (; i < n; ++i) {
    const int w = std::max(0, row[x0 + i] - level);
    sums.mass += w;
    sums.mass_x += static_cast<int64_t>(w) * (x0 + i);
  }
  return sums;
}

// Sums over a blob's box of w = max(0, grey - level), w * x, w * y, of max(0, grey - threshold)
// (the blob's own mass) and of the box's darkest level. Level 0 for a small blob: its
// background-weighted centroid follows once the background (the darkest level, or the threshold)
// is known, as grey - background >= 0 for every pixel of the box: sum (grey - background) =
// g - background * count, and so on. Level = threshold for a large blob. Pixels of other regions
// in the box (all above the threshold) are taken out again with Exclude().
struct BoxSums {
  int level = 0;
  int64_t g = 0, gx = 0, gy = 0, own = 0;
  int64_t count = 0, sum_x = 0, sum_y = 0;
  int64_t above = 0;  // pixels above the threshold (the blob's, and other regions')
  int darkest = 255;

  void Exclude(int grey, int x, int y, int threshold) {
    g -= grey - level;
    gx -= static_cast<int64_t>(grey - level) * x;
    gy -= static_cast<int64_t>(grey - level) * y;
    own -= grey - threshold;
    count -= 1;
    sum_x -= x;
    sum_y -= y;
    above -= 1;
  }
};

// Row y of the box: row[x0, x0 + n), n <= 2048.
inline void SumBoxRow(const uint8_t* row, int x0, int n, int cols, int y, uint8_t threshold,
                      BoxSums* sums) {
  int64_t g = 0, gx = 0;  // gx relative to x0 until the end
  int i = 0;
#ifdef __SSE2__
  const __m128i level = _mm_set1_epi8(static_cast<char>(threshold));
  const __m128i base = _mm_set1_epi8(static_cast<char>(sums->level));
  const __m128i zero = _mm_setzero_si128(), ones = _mm_set1_epi8(-1), step = _mm_set1_epi16(16);
  __m128i j_lo = _mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7);
  __m128i j_hi = _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15);
  const __m128i one = _mm_set1_epi8(1);
  __m128i sad = zero, own = zero, moment = zero, darkest = ones, above = zero;
  for (; i < n && x0 + i + 16 <= cols; i += 16) {
    __m128i v = Load16(row + x0 + i);
    if (n - i < 16) {
      const __m128i keep = KeepFirst(n - i);
      darkest = _mm_min_epu8(darkest, _mm_or_si128(v, _mm_andnot_si128(keep, ones)));
      v = _mm_and_si128(v, keep);
    } else {
      darkest = _mm_min_epu8(darkest, v);
    }
    const __m128i w = _mm_subs_epu8(v, base);
    sad = _mm_add_epi64(sad, _mm_sad_epu8(w, zero));
    own = _mm_add_epi64(own, _mm_sad_epu8(_mm_subs_epu8(v, level), zero));
    above = _mm_add_epi64(
        above,
        _mm_sad_epu8(_mm_andnot_si128(_mm_cmpeq_epi8(_mm_max_epu8(v, level), level), one), zero));
    moment = _mm_add_epi32(moment, _mm_madd_epi16(_mm_unpacklo_epi8(w, zero), j_lo));
    moment = _mm_add_epi32(moment, _mm_madd_epi16(_mm_unpackhi_epi8(w, zero), j_hi));
    j_lo = _mm_add_epi16(j_lo, step);
    j_hi = _mm_add_epi16(j_hi, step);
  }
  sums->above += HorizontalSum64(above);
  darkest = _mm_min_epu8(darkest, _mm_srli_si128(darkest, 8));
  darkest = _mm_min_epu8(darkest, _mm_srli_si128(darkest, 4));
  darkest = _mm_min_epu8(darkest, _mm_srli_si128(darkest, 2));
  darkest = _mm_min_epu8(darkest, _mm_srli_si128(darkest, 1));
  sums->darkest = std::min(sums->darkest, _mm_cvtsi128_si32(darkest) & 0xFF);
  g = HorizontalSum64(sad);
  gx = HorizontalSum32(moment);
  sums->own += HorizontalSum64(own);
#endif
  for (; i < n; ++i) {
    const int grey = row[x0 + i];
    const int w = std::max(0, grey - sums->level);
    g += w;
    gx += static_cast<int64_t>(w) * i;
    sums->own += std::max(0, grey - threshold);
    sums->above += grey > threshold ? 1 : 0;
    sums->darkest = std::min(sums->darkest, grey);
  }
  sums->g += g;
  sums->gx += gx + g * x0;
  sums->gy += g * y;
  sums->count += n;
  sums->sum_x += static_cast<int64_t>(n) * x0 + static_cast<int64_t>(n) * (n - 1) / 2;
  sums->sum_y += static_cast<int64_t>(n) * y;
}

#ifdef __SSE2__
// SumBox for a box of at most 64 px whose last 16-byte block can be loaded whole: vector sums over
// all its rows, reduced once. kRaw: level 0 (w = grey); kCountAbove: count sums->above.
template <int kBlocks, bool kRaw, bool kCountAbove>
void SumBoxBlocks(const cv::Mat& grey, int x0, int n, int y0, int y1, uint8_t threshold,
                  BoxSums* sums) {
  const __m128i level = _mm_set1_epi8(static_cast<char>(threshold));
  const __m128i base = _mm_set1_epi8(static_cast<char>(sums->level));
  const __m128i zero = _mm_setzero_si128(), ones = _mm_set1_epi8(-1);
  const __m128i keep = KeepFirst(n - 16 * (kBlocks - 1));
  const __m128i fill = _mm_andnot_si128(keep, ones);
  __m128i j_lo[kBlocks], j_hi[kBlocks];
  for (int b = 0; b < kBlocks; ++b) {
    j_lo[b] = _mm_add_epi16(_mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7),
                            _mm_set1_epi16(static_cast<int16_t>(16 * b)));
    j_hi[b] = _mm_add_epi16(j_lo[b], _mm_set1_epi16(8));
  }
  const __m128i one = _mm_set1_epi8(1);
  __m128i g = zero, gy = zero, own = zero, moment = zero, darkest = ones, above = zero;
  for (int y = y0; y <= y1; ++y) {
    const uint8_t* row = grey.ptr<uint8_t>(y) + x0;
    const __m128i y64 = _mm_set1_epi64x(y);
    __m128i row_g = zero;
    for (int b = 0; b < kBlocks; ++b) {
      __m128i v = Load16(row + 16 * b);
      if (b == kBlocks - 1) {
        darkest = _mm_min_epu8(darkest, _mm_or_si128(v, fill));
        v = _mm_and_si128(v, keep);
      } else {
        darkest = _mm_min_epu8(darkest, v);
      }
      const __m128i w = kRaw ? v : _mm_subs_epu8(v, base);
      const __m128i over = _mm_subs_epu8(v, level);
      row_g = _mm_add_epi64(row_g, _mm_sad_epu8(w, zero));
      own = _mm_add_epi64(own, _mm_sad_epu8(over, zero));
      if (kCountAbove) {
        above = _mm_add_epi64(
            above, _mm_sad_epu8(_mm_andnot_si128(_mm_cmpeq_epi8(over, zero), one), zero));
      }
      moment = _mm_add_epi32(moment, _mm_madd_epi16(_mm_unpacklo_epi8(w, zero), j_lo[b]));
      moment = _mm_add_epi32(moment, _mm_madd_epi16(_mm_unpackhi_epi8(w, zero), j_hi[b]));
    }
    g = _mm_add_epi64(g, row_g);
    gy = _mm_add_epi64(gy, _mm_mul_epu32(row_g, y64));
  }
  darkest = _mm_min_epu8(darkest, _mm_srli_si128(darkest, 8));
  darkest = _mm_min_epu8(darkest, _mm_srli_si128(darkest, 4));
  darkest = _mm_min_epu8(darkest, _mm_srli_si128(darkest, 2));
  darkest = _mm_min_epu8(darkest, _mm_srli_si128(darkest, 1));
  const int64_t rows = y1 - y0 + 1;
  sums->darkest = std::min(sums->darkest, _mm_cvtsi128_si32(darkest) & 0xFF);
  sums->g += HorizontalSum64(g);
  sums->gx += HorizontalSum32(moment) + HorizontalSum64(g) * x0;
  sums->gy += HorizontalSum64(gy);
  sums->own += HorizontalSum64(own);
  sums->above += HorizontalSum64(above);
  sums->count += n * rows;
  sums->sum_x += rows * (static_cast<int64_t>(n) * x0 + static_cast<int64_t>(n) * (n - 1) / 2);
  sums->sum_y += n * (y0 + y1) * rows / 2;
}
#endif

#ifdef __SSE2__
template <bool kRaw, bool kCountAbove>
void SumBoxBlocksOf(int blocks, const cv::Mat& grey, int x0, int n, int y0, int y1,
                    uint8_t threshold, BoxSums* sums) {
  switch (blocks) {
    case 1:
      return SumBoxBlocks<1, kRaw, kCountAbove>(grey, x0, n, y0, y1, threshold, sums);
    case 2:
      return SumBoxBlocks<2, kRaw, kCountAbove>(grey, x0, n, y0, y1, threshold, sums);
    case 3:
      return SumBoxBlocks<3, kRaw, kCountAbove>(grey, x0, n, y0, y1, threshold, sums);
    default:
      return SumBoxBlocks<4, kRaw, kCountAbove>(grey, x0, n, y0, y1, threshold, sums);
  }
}
#endif

#ifdef MOCAP_HAVE_AVX2
alignas(32) constexpr uint8_t kKeep32[64] = {
    0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
    0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};

__attribute__((target("avx2"), always_inline)) inline __m128i Halves(__m256i v) {
  return _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
}

// SumBoxBlocks with 32-byte blocks: a box of at most 64 px whose last 32-byte block can be loaded
// whole. The column moment from unsigned-by-signed byte products (w <= 255, column < 64: a pair
// sums to at most 2 * 255 * 63 < 2^15, no saturation), widened to 32 bits per row.
template <int kBlocks, bool kRaw, bool kCountAbove>
__attribute__((target("avx2"))) void SumBoxBlocksAvx2(const cv::Mat& grey, int x0, int n, int y0,
                                                      int y1, uint8_t threshold, BoxSums* sums) {
  const __m256i level = _mm256_set1_epi8(static_cast<char>(threshold));
  const __m256i base = _mm256_set1_epi8(static_cast<char>(sums->level));
  const __m256i zero = _mm256_setzero_si256(), ones = _mm256_set1_epi8(-1);
  const __m256i keep =
      _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kKeep32 + 32 - (n - 32 * (kBlocks - 1))));
  const __m256i fill = _mm256_andnot_si256(keep, ones);
  __m256i columns[kBlocks];
  for (int b = 0; b < kBlocks; ++b) {
    columns[b] = _mm256_add_epi8(
        _mm256_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20,
                         21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31),
        _mm256_set1_epi8(static_cast<char>(32 * b)));
  }
  const __m256i one8 = _mm256_set1_epi8(1), one16 = _mm256_set1_epi16(1);
  const __m256i y_step = _mm256_set1_epi64x(1);
  __m256i g = zero, gy = zero, own = zero, moment = zero, darkest = ones, above = zero;
  __m256i y64 = _mm256_set1_epi64x(y0);
  const size_t step = grey.step;
  const uint8_t* row = grey.ptr<uint8_t>(y0) + x0;
  for (int y = y0; y <= y1; ++y, row += step) {
    __m256i row_g = zero;
    for (int b = 0; b < kBlocks; ++b) {
      __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 32 * b));
      if (b == kBlocks - 1) {
        darkest = _mm256_min_epu8(darkest, _mm256_or_si256(v, fill));
        v = _mm256_and_si256(v, keep);
      } else {
        darkest = _mm256_min_epu8(darkest, v);
      }
      const __m256i w = kRaw ? v : _mm256_subs_epu8(v, base);
      const __m256i over = _mm256_subs_epu8(v, level);
      row_g = _mm256_add_epi64(row_g, _mm256_sad_epu8(w, zero));
      own = _mm256_add_epi64(own, _mm256_sad_epu8(over, zero));
      if (kCountAbove) {
        above = _mm256_add_epi64(
            above, _mm256_sad_epu8(_mm256_andnot_si256(_mm256_cmpeq_epi8(over, zero), one8), zero));
      }
      moment =
          _mm256_add_epi32(moment, _mm256_madd_epi16(_mm256_maddubs_epi16(w, columns[b]), one16));
    }
    g = _mm256_add_epi64(g, row_g);
    gy = _mm256_add_epi64(gy, _mm256_mul_epu32(row_g, y64));
    y64 = _mm256_add_epi64(y64, y_step);
  }
  __m128i least =
      _mm_min_epu8(_mm256_castsi256_si128(darkest), _mm256_extracti128_si256(darkest, 1));
  least = _mm_min_epu8(least, _mm_srli_si128(least, 8));
  least = _mm_min_epu8(least, _mm_srli_si128(least, 4));
  least = _mm_min_epu8(least, _mm_srli_si128(least, 2));
  least = _mm_min_epu8(least, _mm_srli_si128(least, 1));
  const __m128i moment128 =
      _mm_add_epi32(_mm256_castsi256_si128(moment), _mm256_extracti128_si256(moment, 1));
  const int64_t rows = y1 - y0 + 1, g_total = HorizontalSum64(Halves(g));
  sums->darkest = std::min(sums->darkest, _mm_cvtsi128_si32(least) & 0xFF);
  sums->g += g_total;
  sums->gx += HorizontalSum32(moment128) + g_total * x0;
  sums->gy += HorizontalSum64(Halves(gy));
  sums->own += HorizontalSum64(Halves(own));
  sums->above += HorizontalSum64(Halves(above));
  sums->count += n * rows;
  sums->sum_x += rows * (static_cast<int64_t>(n) * x0 + static_cast<int64_t>(n) * (n - 1) / 2);
  sums->sum_y += n * (y0 + y1) * rows / 2;
}

template <bool kRaw, bool kCountAbove>
void SumBoxBlocksAvx2Of(int blocks, const cv::Mat& grey, int x0, int n, int y0, int y1,
                        uint8_t threshold, BoxSums* sums) {
  if (blocks == 1)
    return SumBoxBlocksAvx2<1, kRaw, kCountAbove>(grey, x0, n, y0, y1, threshold, sums);
  return SumBoxBlocksAvx2<2, kRaw, kCountAbove>(grey, x0, n, y0, y1, threshold, sums);
}
#endif

// The box [x0, x1] x [y0, y1] into `sums`; sums->above only when `count_above` (else left 0).
void SumBox(const cv::Mat& grey, int x0, int x1, int y0, int y1, uint8_t threshold,
            bool count_above, BoxSums* sums) {
  const int n = x1 - x0 + 1, cols = grey.cols;
#ifdef MOCAP_HAVE_AVX2
  const int blocks32 = (n + 31) >> 5;
  if (kHaveAvx2 && n <= 64 && x0 + 32 * blocks32 <= cols) {
    const bool raw = sums->level == 0;
    if (raw && count_above)
      return SumBoxBlocksAvx2Of<true, true>(blocks32, grey, x0, n, y0, y1, threshold, sums);
    if (raw) return SumBoxBlocksAvx2Of<true, false>(blocks32, grey, x0, n, y0, y1, threshold, sums);
    if (count_above)
      return SumBoxBlocksAvx2Of<false, true>(blocks32, grey, x0, n, y0, y1, threshold, sums);
    return SumBoxBlocksAvx2Of<false, false>(blocks32, grey, x0, n, y0, y1, threshold, sums);
  }
#endif
#ifdef __SSE2__
  const int blocks = (n + 15) >> 4;
  if (n <= 64 && x0 + 16 * blocks <= cols) {
    const bool raw = sums->level == 0;
    if (raw && count_above)
      return SumBoxBlocksOf<true, true>(blocks, grey, x0, n, y0, y1, threshold, sums);
    if (raw) return SumBoxBlocksOf<true, false>(blocks, grey, x0, n, y0, y1, threshold, sums);
    if (count_above)
      return SumBoxBlocksOf<false, true>(blocks, grey, x0, n, y0, y1, threshold, sums);
    return SumBoxBlocksOf<false, false>(blocks, grey, x0, n, y0, y1, threshold, sums);
  }
#endif
  for (int y = y0; y <= y1; ++y) SumBoxRow(grey.ptr<uint8_t>(y), x0, n, cols, y, threshold, sums);
}

// The centroid and own mass from the box's sums: background-weighted (level 0), or weighted by
// grey - threshold (level = threshold).
void SetFromBoxSums(const BoxSums& sums, uint8_t threshold, Blob* blob) {
  const int64_t background = sums.level == 0 ? std::min<int>(threshold, sums.darkest) : 0;
  const int64_t mass = sums.g - background * sums.count;
  const int64_t mass_x = sums.gx - background * sums.sum_x;
  const int64_t mass_y = sums.gy - background * sums.sum_y;
  blob->mass = sums.own;
  blob->centroid_px = Eigen::Vector2d(static_cast<double>(mass_x) / static_cast<double>(mass),
                                      static_cast<double>(mass_y) / static_cast<double>(mass));
}

inline uint64_t Dilate(uint64_t bits) { return bits | (bits << 1) | (bits >> 1); }

inline int BitCount(uint64_t bits) {  // SWAR: no POPCNT in the baseline x86-64 instruction set
  bits -= (bits >> 1) & 0x5555555555555555u;
  bits = (bits & 0x3333333333333333u) + ((bits >> 2) & 0x3333333333333333u);
  bits = (bits + (bits >> 4)) & 0x0F0F0F0F0F0F0F0Fu;
  return static_cast<int>((bits * 0x0101010101010101u) >> 56);
}

// The runs of `fg` holding a bit of `seeds` (seeds within fg): upwards from each run's lowest
// seed by a carry, then downwards by a doubling (Kogge-Stone) fill. No branches: 0 gives 0.
inline uint64_t RunsHolding(uint64_t seeds, uint64_t fg) {
  uint64_t gen = fg & (((fg + seeds) ^ fg) | seeds);
  uint64_t pro = fg;
  gen |= pro & (gen >> 1);
  pro &= pro >> 1;
  gen |= pro & (gen >> 2);
  pro &= pro >> 2;
  gen |= pro & (gen >> 4);
  pro &= pro >> 4;
  gen |= pro & (gen >> 8);
  pro &= pro >> 8;
  gen |= pro & (gen >> 16);
  pro &= pro >> 16;
  gen |= pro & (gen >> 32);
  return gen;
}

// RunsHolding(touch, fg), without the fill when the neighbouring row touches all of fg (moving
// away from a disc's middle row, runs only shrink: the usual case, a predictable branch).
inline uint64_t Grow(uint64_t touch, uint64_t fg) {
  return touch == fg ? fg : RunsHolding(touch, fg);
}

// Foreground bit masks of rows y0 .. y0 + h - 1, columns x .. x + n - 1 (n <= 64), kBlocks = the
// 16-byte blocks that cover n, all within the rows.
template <int kBlocks>
void RowMasks(const cv::Mat& grey, int x, int n, int y0, int h, uint8_t threshold,
              uint64_t* masks) {
  const uint64_t keep = n < 64 ? (uint64_t{1} << n) - 1 : ~uint64_t{0};
#ifdef __SSE2__
  const __m128i level = _mm_set1_epi8(static_cast<char>(threshold));
  for (int r = 0; r < h; ++r) {
    const uint8_t* row = grey.ptr<uint8_t>(y0 + r) + x;
    uint64_t mask = 0;
    for (int b = 0; b < kBlocks; ++b) {
      mask |= static_cast<uint64_t>(AboveMask(Load16(row + 16 * b), level)) << (16 * b);
    }
    masks[r] = mask & keep;
  }
#else
  for (int r = 0; r < h; ++r)
    masks[r] = AboveMask64(grey.ptr<uint8_t>(y0 + r), x, n, grey.cols, threshold);
#endif
}

#ifdef MOCAP_HAVE_AVX2
// RowMasks with 32-byte compares: kBlocks = the 32-byte blocks that cover n, all within the rows.
template <int kBlocks>
__attribute__((target("avx2"))) void RowMasksAvx2(const cv::Mat& grey, int x, int n, int y0, int h,
                                                  uint8_t threshold, uint64_t* masks) {
  const uint64_t keep = n < 64 ? (uint64_t{1} << n) - 1 : ~uint64_t{0};
  const __m256i level = _mm256_set1_epi8(static_cast<char>(threshold));
  const size_t step = grey.step;
  const uint8_t* row = grey.ptr<uint8_t>(y0) + x;
  for (int r = 0; r < h; ++r, row += step) {
    uint64_t mask = 0;
    for (int b = 0; b < kBlocks; ++b) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 32 * b));
      const uint32_t at_most = static_cast<uint32_t>(
          _mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(v, level), level)));
      mask |= static_cast<uint64_t>(~at_most) << (32 * b);
    }
    masks[r] = mask & keep;
  }
}
#endif

void WindowMasks(const cv::Mat& grey, cv::Rect window, uint8_t threshold, uint64_t* masks) {
#ifdef MOCAP_HAVE_AVX2
  const int blocks32 = (window.width + 31) >> 5;
  if (kHaveAvx2 && window.x + 32 * blocks32 <= grey.cols) {
    if (blocks32 == 1) {
      return RowMasksAvx2<1>(grey, window.x, window.width, window.y, window.height, threshold,
                             masks);
    }
    return RowMasksAvx2<2>(grey, window.x, window.width, window.y, window.height, threshold, masks);
  }
#endif
  const int blocks = (window.width + 15) >> 4;
  if (window.x + 16 * blocks <= grey.cols) {
    switch (blocks) {
      case 1:
        return RowMasks<1>(grey, window.x, window.width, window.y, window.height, threshold, masks);
      case 2:
        return RowMasks<2>(grey, window.x, window.width, window.y, window.height, threshold, masks);
      case 3:
        return RowMasks<3>(grey, window.x, window.width, window.y, window.height, threshold, masks);
      default:
        return RowMasks<4>(grey, window.x, window.width, window.y, window.height, threshold, masks);
    }
  }
  for (int r = 0; r < window.height; ++r) {
    masks[r] =
        AboveMask64(grey.ptr<uint8_t>(window.y + r), window.x, window.width, grey.cols, threshold);
  }
}

// The region rows[lo..hi] of a bit window: its area, its columns, and whether foreground of rows
// lo - 1 .. hi + 1 (those within the window's h rows) lies outside it (other regions' pixels).
struct RegionRows {
  int area = 0;
  uint64_t columns = 0;
  bool others = false;
};

template <bool kPopcnt>
inline RegionRows SummarizeRows(const uint64_t* fg, const uint64_t* bits, int lo, int hi, int h) {
  RegionRows rows;
  uint64_t others = (lo > 0 ? fg[lo - 1] : 0) | (hi + 1 < h ? fg[hi + 1] : 0);
  for (int r = lo; r <= hi; ++r) {
    rows.columns |= bits[r];
    others |= fg[r] & ~bits[r];
    rows.area += kPopcnt ? __builtin_popcountll(bits[r]) : BitCount(bits[r]);
  }
  rows.others = others != 0;
  return rows;
}

#ifdef MOCAP_HAVE_AVX2
__attribute__((target("popcnt"))) RegionRows SummarizeRowsPopcnt(const uint64_t* fg,
                                                                 const uint64_t* bits, int lo,
                                                                 int hi, int h) {
  return SummarizeRows<true>(fg, bits, lo, hi, h);
}
#endif

RegionRows Summarize(const uint64_t* fg, const uint64_t* bits, int lo, int hi, int h) {
#ifdef MOCAP_HAVE_AVX2
  if (kHaveAvx2) return SummarizeRowsPopcnt(fg, bits, lo, hi, h);
#endif
  return SummarizeRows<false>(fg, bits, lo, hi, h);
}

}  // namespace

void BlobLabeller::Begin(const cv::Mat& grey, uint8_t threshold, cv::Rect window) {
  MOCAP_CHECK(grey.type() == CV_8UC1);
  grey_ = &grey;
  threshold_ = threshold;
  window_ = window & cv::Rect(0, 0, grey.cols, grey.rows);
  runs_.clear();
  nodes_.clear();
  row_begin_.assign(1, 0);
  finished_.clear();
}

#ifdef MOCAP_HAVE_AVX2
struct BlockWords {
  uint64_t lo, hi;  // bit i: byte i, byte 64 + i of the block above the threshold
};

// Foreground masks of the 128 bytes at p, from four 32-byte compares.
__attribute__((target("avx2"))) BlockWords BlockMasksAvx2(const uint8_t* p, uint8_t threshold) {
  const __m256i level = _mm256_set1_epi8(static_cast<char>(threshold));
  const auto* v = reinterpret_cast<const __m256i*>(p);
  return {Above32(_mm256_loadu_si256(v), level) | Above32(_mm256_loadu_si256(v + 1), level) << 32,
          Above32(_mm256_loadu_si256(v + 2), level) | Above32(_mm256_loadu_si256(v + 3), level)
                                                          << 32};
}
#endif

// Runs of row y within the window: which 128-byte blocks hold foreground (NonEmptyBlocks, no
// branch per block), then the runs of those blocks from 64-bit masks, joined across words. Few
// data-dependent branches: a mispredicted one costs as much as a 128-byte block's test.
// An empty row (the usual case) costs its block test only: the run extraction, with its
// registers to save, is called for the others.
inline void BlobLabeller::ScanRow(int y) {
  const uint8_t* row = grey_->ptr<uint8_t>(y) + window_.x;
  const int len = window_.width;
  if (y + kPrefetchRows < window_.y + window_.height) {  // a line of the row 8 below per 64 bytes
    const uint8_t* ahead = grey_->ptr<uint8_t>(y + kPrefetchRows) + window_.x;
    int i = 0;
    for (; i + 256 <= len; i += 256) {
      __builtin_prefetch(ahead + i);
      __builtin_prefetch(ahead + i + 64);
      __builtin_prefetch(ahead + i + 128);
      __builtin_prefetch(ahead + i + 192);
    }
    for (; i < len; i += 64) __builtin_prefetch(ahead + i);
  }
  const uint64_t first_blocks = NonEmptyBlocks(row, std::min(8192, len), threshold_);
  if (first_blocks != 0 || len > 8192) ScanRowRuns(y, first_blocks);
}

// `first_blocks`: NonEmptyBlocks of the row's first 8192 bytes.
void BlobLabeller::ScanRowRuns(int y, uint64_t first_blocks) {
  const uint8_t* row = grey_->ptr<uint8_t>(y) + window_.x;
  const int len = window_.width, x0 = window_.x;
  int open = -1;        // start of a run reaching the end of the last word looked at
  int looked_end = -1;  // one past that word
  auto take_word = [&](uint64_t w, int base) __attribute__((always_inline)) {
    if (open >= 0 && base != looked_end) {  // the words between were empty
      AddRun(y, x0 + open, x0 + looked_end - 1);
      open = -1;
    }
    if (open >= 0) {
      if (w & 1) {
        if (~w == 0) {  // the run goes on through this word
          looked_end = base + 64;
          return;
        }
        const int run_len = __builtin_ctzll(~w);
        AddRun(y, x0 + open, x0 + base + run_len - 1);
        w &= ~uint64_t{0} << run_len;
      } else {
        AddRun(y, x0 + open, x0 + base - 1);
      }
      open = -1;
    }
    while (w != 0) {
      const int s = __builtin_ctzll(w);
      const uint64_t past = w + (w & (~w + 1));  // carries just past the lowest run
      if (past == 0) {                           // it reaches bit 63: may go on in the next word
        open = base + s;
        break;
      }
      AddRun(y, x0 + base + s, x0 + base + __builtin_ctzll(past) - 1);
      w &= past;
    }
    looked_end = base + 64;
  };
  for (int chunk = 0; chunk < len; chunk += 8192) {
    const int chunk_len = std::min(8192, len - chunk);
    for (uint64_t blocks = chunk == 0 ? first_blocks
                                      : NonEmptyBlocks(row + chunk, chunk_len, threshold_);
         blocks != 0; blocks &= blocks - 1) {
      const int base = chunk + 128 * __builtin_ctzll(blocks);
#ifdef MOCAP_HAVE_AVX2
      if (kHaveAvx2 && base + 128 <= len) {
        const BlockWords words = BlockMasksAvx2(row + base, threshold_);
        take_word(words.lo, base);
        take_word(words.hi, base + 64);
        continue;
      }
#endif
      take_word(AboveMask64(row, base, std::min(64, len - base), len, threshold_), base);
      if (len - base > 64) {
        take_word(AboveMask64(row, base + 64, std::min(64, len - base - 64), len, threshold_),
                  base + 64);
      }
    }
  }
  if (open >= 0) AddRun(y, x0 + open, x0 + std::min(looked_end, len) - 1);
}

inline void BlobLabeller::AddRun(int y, int x0, int x1) {
  Node node;
  node.parent = static_cast<int>(runs_.size());
  node.last_y = y;
  node.area = x1 - x0 + 1;
  node.min_x = x0;
  node.max_x = x1;
  node.min_y = node.max_y = y;
  runs_.push_back({y, x0, x1});
  nodes_.push_back(node);
}

int BlobLabeller::Find(int run) {
  while (nodes_[run].parent != run) {
    nodes_[run].parent = nodes_[nodes_[run].parent].parent;  // path halving
    run = nodes_[run].parent;
  }
  return run;
}

// The root is the region's first run in raster order (the smaller index), which keeps the
// order of LabelFrame's output and names the region's first pixel.
void BlobLabeller::Union(int a, int b) {
  int keep = Find(a), gone = Find(b);
  if (keep == gone) return;
  if (gone < keep) std::swap(keep, gone);
  Node& k = nodes_[keep];
  const Node& g = nodes_[gone];
  nodes_[gone].parent = keep;
  k.area += g.area;
  k.min_x = std::min(k.min_x, g.min_x);
  k.max_x = std::max(k.max_x, g.max_x);
  k.min_y = std::min(k.min_y, g.min_y);
  k.max_y = std::max(k.max_y, g.max_y);
  k.last_y = std::max(k.last_y, g.last_y);
}

// Union(prev, cur) for a run `cur` of the row being joined that is joined to nothing yet (a root
// of its own, after every run of the rows above: the root kept is prev's, and cur's row is the
// region's lowest so far).
inline void BlobLabeller::Attach(int prev, int cur) {
  const int keep = Find(prev);
  Node& k = nodes_[keep];
  Node& c = nodes_[cur];
  c.parent = keep;
  k.area += c.area;
  k.min_x = std::min(k.min_x, c.min_x);
  k.max_x = std::max(k.max_x, c.max_x);
  k.max_y = c.max_y;
  k.last_y = c.last_y;
}

// 8-connected: runs of adjacent rows touch when their column ranges, grown by one, overlap.
void BlobLabeller::ConnectRows(int prev_begin, int prev_end, int cur_begin, int cur_end) {
  int i = prev_begin, j = cur_begin;
  int attached = -1;  // the last run of this row joined to the rows above
  while (i < prev_end && j < cur_end) {
    const BlobRun& p = runs_[i];
    const BlobRun& c = runs_[j];
    if (p.x0 <= c.x1 + 1 && c.x0 <= p.x1 + 1) {
      if (j != attached) {
        Attach(i, j);
        attached = j;
      } else {
        Union(i, j);
      }
    }
    if (p.x1 < c.x1) {
      ++i;
    } else {
      ++j;
    }
  }
}

void BlobLabeller::LabelRows(bool stream) {
  const int y0 = window_.y, y_end = window_.y + window_.height;
  for (int y = y0; y < y_end; ++y) {
    const int prev_begin = y > y0 ? row_begin_[y - y0 - 1] : 0;
    const int cur_begin = static_cast<int>(runs_.size());
    ScanRow(y);
    const int cur_end = static_cast<int>(runs_.size());
    row_begin_.push_back(cur_end);
    if (y == y0) continue;
    if (prev_begin < cur_begin && cur_begin < cur_end) {
      ConnectRows(prev_begin, cur_begin, cur_begin, cur_end);
    }
    if (!stream) continue;
    // A region with a run on row y has last_y == y: the run's own, kept by Union.
    if (prev_begin < cur_begin) FinishRowsAbove(y);
  }
  if (!stream || window_.height == 0) return;
  const int last = window_.height - 1;
  for (int r = row_begin_[last]; r < row_begin_[last + 1]; ++r) {
    const int root = Find(r);
    if (!nodes_[root].done) Finish(root);
  }
}

// Regions with a run on row y - 1 and none on row y are complete.
void BlobLabeller::FinishRowsAbove(int y) {
  const int r = y - 1 - window_.y;
  for (int k = row_begin_[r]; k < row_begin_[r + 1]; ++k) {
    const int root = Find(k);
    if (!nodes_[root].done && nodes_[root].last_y < y) Finish(root);
  }
}

void BlobLabeller::Finish(int root) {
  nodes_[root].done = true;
  if (known_ != nullptr && known_->Find(runs_[root].x0, runs_[root].y) >= 0) return;
  Blob blob = MakeBlob(nodes_[root]);
  if (accept_ != nullptr && *accept_ && !(*accept_)(blob)) return;
  if (blob.area_px <= kMaxRefinedArea) {
    MeasureSmall(root, &blob);
  } else {
    MeasureLarge(root, &blob);
  }
  finished_.emplace_back(root, blob);
}

void BlobLabeller::LabelFrame(const cv::Mat& grey, uint8_t threshold, const FrameBlobs* known,
                              const Accept& accept, std::vector<Blob>* blobs) {
  Begin(grey, threshold, cv::Rect(0, 0, grey.cols, grey.rows));
  known_ = known;
  accept_ = &accept;
  LabelRows(/*stream=*/true);
  known_ = nullptr;
  accept_ = nullptr;
  std::sort(finished_.begin(), finished_.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [root, blob] : finished_) blobs->push_back(blob);
}

int BlobLabeller::RunAt(int x, int y) const {
  const int r = y - window_.y;
  for (int k = row_begin_[r]; k < row_begin_[r + 1]; ++k) {
    if (x >= runs_[k].x0 && x <= runs_[k].x1) return k;
  }
  return -1;
}

bool BlobLabeller::TouchesWindowEdge(const Node& region) const {
  const int x_end = window_.x + window_.width, y_end = window_.y + window_.height;
  return (region.min_x == window_.x && window_.x > 0) ||
         (region.max_x == x_end - 1 && x_end < grey_->cols) ||
         (region.min_y == window_.y && window_.y > 0) ||
         (region.max_y == y_end - 1 && y_end < grey_->rows);
}

Blob BlobLabeller::BlobAt(const cv::Mat& grey, uint8_t threshold, int seed_x, int seed_y,
                          cv::Rect first_window) {
  MOCAP_CHECK(grey.type() == CV_8UC1);
  MOCAP_CHECK(seed_x >= 0 && seed_y >= 0 && seed_x < grey.cols && seed_y < grey.rows);
  MOCAP_CHECK(grey.ptr<uint8_t>(seed_y)[seed_x] > threshold);
  cv::Rect window = first_window.empty() ? cv::Rect(seed_x - 8, seed_y - 8, 17, 17) : first_window;
  window |= cv::Rect(seed_x, seed_y, 1, 1);
  while (true) {
    Begin(grey, threshold, window);
    if (window_.width <= 64) {
      const Node region = FillBits(seed_x, seed_y);
      if (!TouchesWindowEdge(region)) {
        last_blob_ = BlobFromBits(region);
        last_from_bits_ = true;
        return last_blob_;
      }
    } else {
      LabelRows(/*stream=*/false);
      const int root = Find(RunAt(seed_x, seed_y));
      if (!TouchesWindowEdge(nodes_[root])) {
        Blob blob = MakeBlob(nodes_[root]);
        if (blob.area_px <= kMaxRefinedArea) {
          MeasureSmall(root, &blob);
        } else {
          MeasureLarge(root, &blob);
        }
        blob_runs_.clear();
        for (int k = root; k < static_cast<int>(runs_.size()); ++k) {
          if (Find(k) == root) blob_runs_.push_back(runs_[k]);
        }
        last_blob_ = blob;
        last_from_bits_ = false;
        return blob;
      }
    }
    // Possibly cut by the window: label a larger one (at worst the whole image, never cut).
    const int grow = std::max(window_.width, window_.height) / 2 + 1;
    window = cv::Rect(window_.x - grow, window_.y - grow, window_.width + 2 * grow,
                      window_.height + 2 * grow);
  }
}

int BlobLabeller::AddLastBlobTo(FrameBlobs* blobs) const {
  if (!last_from_bits_) return blobs->Add(last_blob_, blob_runs_);
  const int first = last_blob_.min_y - window_.y, shift = last_blob_.min_x - window_.x;
  shifted_rows_.resize(last_blob_.BoxHeight());
  for (int r = 0; r < last_blob_.BoxHeight(); ++r)
    shifted_rows_[r] = blob_bits_[first + r] >> shift;
  return blobs->AddRows(last_blob_, shifted_rows_.data());
}

std::vector<BlobRun> BlobLabeller::LastBlobRuns() const {
  if (!last_from_bits_) return blob_runs_;
  std::vector<BlobRun> runs;
  for (int y = last_blob_.min_y; y <= last_blob_.max_y; ++y) {
    const uint64_t bits = blob_bits_[y - window_.y];
    for (int i = 0; i < 64; ++i) {
      if (!((bits >> i) & 1)) continue;
      const int start = i;
      while (i + 1 < 64 && ((bits >> (i + 1)) & 1)) ++i;
      runs.push_back({y, window_.x + start, window_.x + i});
    }
  }
  return runs;
}

// Area, box and border flag; mass and centroid come from the Measure functions.
Blob BlobLabeller::MakeBlob(const Node& region) const {
  Blob blob;
  blob.area_px = region.area;
  blob.min_x = region.min_x;
  blob.max_x = region.max_x;
  blob.min_y = region.min_y;
  blob.max_y = region.max_y;
  blob.touches_border = region.min_x == 0 || region.min_y == 0 || region.max_x == grey_->cols - 1 ||
                        region.max_y == grey_->rows - 1;
  return blob;
}

// A large blob: mass and centroid weighted by (grey - threshold) over its own runs.
void BlobLabeller::MeasureLarge(int root, Blob* blob) {
  const Node& n = nodes_[root];
  int64_t mass = 0, mass_x = 0, mass_y = 0;
  for (int y = n.min_y; y <= n.max_y; ++y) {
    const uint8_t* row = grey_->ptr<uint8_t>(y);
    const int r = y - window_.y;
    for (int k = row_begin_[r]; k < row_begin_[r + 1]; ++k) {
      if (runs_[k].x0 > n.max_x) break;
      if (runs_[k].x1 < n.min_x || Find(k) != root) continue;
      const Sums sums =
          WeightedSums(row, runs_[k].x0, runs_[k].x1 - runs_[k].x0 + 1, grey_->cols, threshold_);
      mass += sums.mass;
      mass_x += sums.mass_x;
      mass_y += sums.mass * y;
    }
  }
  blob->mass = mass;
  blob->centroid_px = Eigen::Vector2d(static_cast<double>(mass_x) / static_cast<double>(mass),
                                      static_cast<double>(mass_y) / static_cast<double>(mass));
}

// A small blob's centroid over its bounding box grown by one pixel, weighted by grey minus the
// box's darkest level (the background: blob pixels are all above the threshold, so the darkest
// pixel at or below it is the box's minimum): the dim edge pixels below the threshold carry the
// sub-pixel position of a small marker too (a 2-pixel disc has half its light there). Pixels of
// other regions inside the box are left out. One vectorized pass over the box's rows, which also
// gives the blob's own mass. Every row of the box is labelled (LabelFrame finishes a region one
// row below its last; BlobAt's window holds the grown box).
void BlobLabeller::MeasureSmall(int root, Blob* blob) {
  const int cols = grey_->cols;
  const int x0 = std::max(blob->min_x - 1, 0), x1 = std::min(blob->max_x + 1, cols - 1);
  const int y0 = std::max(blob->min_y - 1, 0), y1 = std::min(blob->max_y + 1, grey_->rows - 1);
  BoxSums sums;
  SumBox(*grey_, x0, x1, y0, y1, threshold_, /*count_above=*/true, &sums);
  // Only the blob above the threshold in its box (the usual case): nothing to take out.
  for (int y = y0; y <= y1 && sums.above != blob->area_px; ++y) {
    const uint8_t* row = grey_->ptr<uint8_t>(y);
    const int r = y - window_.y;
    for (int k = row_begin_[r]; k < row_begin_[r + 1]; ++k) {  // other regions' pixels
      if (runs_[k].x1 < x0) continue;
      if (runs_[k].x0 > x1) break;
      if (Find(k) == root) continue;
      for (int x = std::max(runs_[k].x0, x0); x <= std::min(runs_[k].x1, x1); ++x) {
        sums.Exclude(row[x], x, y, threshold_);
      }
    }
  }
  SetFromBoxSums(sums, threshold_, blob);
}

// The seed's region within the window (at most 64 px wide), as bits: fg_bits_ is the foreground,
// blob_bits_ the region. Rows are swept down and up, each taking the runs of its foreground that
// touch the region's bits on the neighbouring row, until nothing changes; a sweep stops at the
// first row without any (the region's rows are contiguous). Returns the region's area and box.
BlobLabeller::Node BlobLabeller::FillBits(int seed_x, int seed_y) {
  const int h = window_.height;
  if (static_cast<int>(fg_bits_.size()) < h) {
    fg_bits_.resize(h);
    blob_bits_.resize(h);
  }
  std::fill(blob_bits_.begin(), blob_bits_.begin() + h, 0);
  WindowMasks(*grey_, window_, threshold_, fg_bits_.data());
  const uint64_t* fg = fg_bits_.data();
  uint64_t* bits = blob_bits_.data();
  const int seed_r = seed_y - window_.y;
  bits[seed_r] = RunsHolding(uint64_t{1} << (seed_x - window_.x), fg[seed_r]);
  int lo = seed_r, hi = seed_r;
  // Down, then up; again while the up sweep gave a row bits that reach into the row below it
  // (a region that turns back, like a U); the down sweep's gains are all seen by the up sweep.
  // RunsHolding(0, fg) is 0: no branch on which rows gain (not predictable), only in Grow.
  for (uint64_t again = 1; again != 0;) {
    again = 0;
    uint64_t back = 0;  // a row's bits reach runs of the row above that are not taken yet
    // The neighbouring row swept last: its bits, foreground and dilated bits, kept in registers.
    uint64_t near = bits[lo], near_fg = fg[lo], near_wide = Dilate(near);
    for (int r = lo + 1; r < h; ++r) {
      const uint64_t f = fg[r];
      const uint64_t cur = bits[r] | Grow(f & near_wide & ~bits[r], f);
      const uint64_t cur_wide = Dilate(cur);
      bits[r] = cur;
      back |= near_fg & cur_wide & ~near;
      if (cur == 0) break;
      hi = r;
      near = cur, near_fg = f, near_wide = cur_wide;
    }
    // Without `back`, rows lo..hi are complete with respect to both neighbours.
    const int up_from = back != 0 ? hi - 1 : lo - 1;
    near = bits[up_from + 1], near_fg = fg[up_from + 1], near_wide = Dilate(near);
    for (int r = up_from; r >= 0; --r) {
      const uint64_t f = fg[r];
      const uint64_t cur = bits[r] | Grow(f & near_wide & ~bits[r], f);
      const uint64_t cur_wide = Dilate(cur);
      bits[r] = cur;
      again |= near_fg & cur_wide & ~near;
      if (cur == 0) break;
      lo = std::min(lo, r);
      near = cur, near_fg = f, near_wide = cur_wide;
    }
  }
  const RegionRows rows = Summarize(fg, bits, lo, hi, h);
  window_has_others_ = rows.others;
  Node region;
  region.area = rows.area;
  region.min_x = window_.x + __builtin_ctzll(rows.columns);
  region.max_x = window_.x + 63 - __builtin_clzll(rows.columns);
  region.min_y = window_.y + lo;
  region.max_y = window_.y + hi;
  return region;
}

Blob BlobLabeller::BlobFromBits(const Node& region) {
  Blob blob = MakeBlob(region);
  const int cols = grey_->cols;
  // Small: the box grown by one pixel, background-weighted. Large: the box, (grey - threshold).
  const bool small = blob.area_px <= kMaxRefinedArea;
  const int ring = small ? 1 : 0;
  const int x0 = std::max(blob.min_x - ring, 0), x1 = std::min(blob.max_x + ring, cols - 1);
  const int y0 = std::max(blob.min_y - ring, 0);
  const int y1 = std::min(blob.max_y + ring, grey_->rows - 1);
  BoxSums sums;
  sums.level = small ? 0 : threshold_;
  SumBox(*grey_, x0, x1, y0, y1, threshold_, /*count_above=*/false, &sums);
  for (int y = y0; y <= y1 && window_has_others_; ++y) {  // other regions' pixels
    const uint8_t* row = grey_->ptr<uint8_t>(y);
    const int r = y - window_.y;
    uint64_t others = fg_bits_[r] & ~blob_bits_[r];
    if (others == 0) continue;
    others &= ~uint64_t{0} << (x0 - window_.x);
    if (x1 - window_.x < 63) others &= (uint64_t{2} << (x1 - window_.x)) - 1;
    for (; others != 0; others &= others - 1) {
      const int x = window_.x + __builtin_ctzll(others);
      sums.Exclude(row[x], x, y, threshold_);
    }
  }
  SetFromBoxSums(sums, threshold_, &blob);
  return blob;
}

std::optional<Eigen::Vector2i> RingSearch(const cv::Mat& grey, uint8_t threshold,
                                          const Eigen::Vector2d& centre_px, int max_radius,
                                          const FrameBlobs* blobs,
                                          const std::vector<char>* skip_claimed) {
  const int width = grey.cols, height = grey.rows;
  if (!std::isfinite(centre_px.x()) || !std::isfinite(centre_px.y())) return std::nullopt;
  if (centre_px.x() < -max_radius - 1 || centre_px.y() < -max_radius - 1 ||
      centre_px.x() > width + max_radius || centre_px.y() > height + max_radius) {
    return std::nullopt;
  }
  // Rounded half away from zero, as std::lround (a library call), for |value| < 2^31.
  auto round = [](double v) {
    return v >= 0 ? static_cast<int>(v + 0.5) : -static_cast<int>(0.5 - v);
  };
  const int cx = round(centre_px.x());
  const int cy = round(centre_px.y());
  std::optional<Eigen::Vector2i> best;
  double best_d2 = 0;
  auto consider = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    if (grey.ptr<uint8_t>(y)[x] <= threshold) return;
    if (skip_claimed != nullptr) {
      const int b = blobs->Find(x, y);
      if (b >= 0 && (*skip_claimed)[b]) return;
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

namespace {

int FindFirstAboveSse2(const uint8_t* row, int n, uint8_t threshold) {
  int i = 0;
#ifdef __SSE2__
  if (n >= 16) {
    const __m128i level = _mm_set1_epi8(static_cast<char>(threshold));
    uint32_t above = AboveMask(Load16(row), level);
    if (above != 0) return __builtin_ctz(above);
    // Then aligned blocks: their loads fold into the max instructions.
    i = 16 - static_cast<int>(reinterpret_cast<uintptr_t>(row) & 15);
    auto at = [&](int k) { return _mm_load_si128(reinterpret_cast<const __m128i*>(row + i) + k); };
    for (; i + 128 <= n; i += 128) {
      const __m128i a = _mm_max_epu8(_mm_max_epu8(at(0), at(1)), _mm_max_epu8(at(2), at(3)));
      const __m128i b = _mm_max_epu8(_mm_max_epu8(at(4), at(5)), _mm_max_epu8(at(6), at(7)));
      if (AboveMask(_mm_max_epu8(a, b), level) != 0) break;  // found below, in these 128 bytes
    }
    for (; i + 16 <= n; i += 16) {
      above = AboveMask(at(0), level);
      if (above != 0) return i + __builtin_ctz(above);
    }
    if (i == n) return -1;
    // The last 16 bytes, unaligned, without the ones already tested.
    above = AboveMask(Load16(row + n - 16), level) >> (i - (n - 16));
    return above != 0 ? i + __builtin_ctz(above) : -1;
  }
#endif
  for (; i < n; ++i) {
    if (row[i] > threshold) return i;
  }
  return -1;
}

#if defined(__GNUC__) && defined(__x86_64__)
// The same with 32-byte AVX2 compares (half the instructions), for processors that have them.

__attribute__((target("avx2"))) int FindFirstAboveAvx2(const uint8_t* row, int n,
                                                       uint8_t threshold) {
  if (n < 32) return FindFirstAboveSse2(row, n, threshold);
  const __m256i level = _mm256_set1_epi8(static_cast<char>(threshold));
  const auto* p = reinterpret_cast<const __m256i*>(row);
  int i = 0;
  for (; i + 128 <= n; i += 128, p += 4) {
    const __m256i a = _mm256_loadu_si256(p), b = _mm256_loadu_si256(p + 1);
    const __m256i c = _mm256_loadu_si256(p + 2), d = _mm256_loadu_si256(p + 3);
    const __m256i m = _mm256_max_epu8(_mm256_max_epu8(a, b), _mm256_max_epu8(c, d));
    if (_mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(m, level), level)) != -1) {
      // In these 128 bytes: the first one from the four 32-byte masks, without a loop.
      const uint64_t lo = Above32(a, level) | Above32(b, level) << 32;
      const uint64_t hi = Above32(c, level) | Above32(d, level) << 32;
      return i + (lo != 0 ? __builtin_ctzll(lo) : 64 + __builtin_ctzll(hi));
    }
  }
  // Bit k of `above`: byte k of the 32 at offset i is above the threshold.
  for (; i + 32 <= n; i += 32) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + i));
    const uint32_t above = ~static_cast<uint32_t>(
        _mm256_movemask_epi8(_mm256_cmpeq_epi8(_mm256_max_epu8(v, level), level)));
    if (above != 0) return i + __builtin_ctz(above);
  }
  if (i == n) return -1;
  // The last 32 bytes, without the ones already tested.
  const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + n - 32));
  const uint32_t above = ~static_cast<uint32_t>(_mm256_movemask_epi8(
                             _mm256_cmpeq_epi8(_mm256_max_epu8(v, level), level))) >>
                         (i - (n - 32));
  return above != 0 ? i + __builtin_ctz(above) : -1;
}
#endif

uint64_t NonEmptyBlocksSse2(const uint8_t* row, int n, uint8_t threshold) {
  uint64_t blocks = 0;
  int i = 0, k = 0;
#ifdef __SSE2__
  const __m128i level = _mm_set1_epi8(static_cast<char>(threshold));
  auto max128 = [](const uint8_t* p) {
    const __m128i a = _mm_max_epu8(_mm_max_epu8(Load16(p), Load16(p + 16)),
                                   _mm_max_epu8(Load16(p + 32), Load16(p + 48)));
    const __m128i b = _mm_max_epu8(_mm_max_epu8(Load16(p + 64), Load16(p + 80)),
                                   _mm_max_epu8(Load16(p + 96), Load16(p + 112)));
    return _mm_max_epu8(a, b);
  };
  for (; i + 128 <= n; i += 128, ++k) {
    blocks |= static_cast<uint64_t>(AboveMask(max128(row + i), level) != 0) << k;
  }
  if (i < n && n >= 128) {  // the last 128 bytes, overlapping the block before
    blocks |= static_cast<uint64_t>(AboveMask(max128(row + n - 128), level) != 0) << k;
    return blocks;
  }
#endif
  if (i < n) {
    const int rest = n - i;
    const uint64_t any = AboveMask64(row, i, std::min(64, rest), n, threshold) |
                         (rest > 64 ? AboveMask64(row, i + 64, rest - 64, n, threshold) : 0);
    blocks |= static_cast<uint64_t>(any != 0) << k;
  }
  return blocks;
}

#ifdef MOCAP_HAVE_AVX2
__attribute__((target("avx2"))) uint64_t NonEmptyBlocksAvx2(const uint8_t* row, int n,
                                                            uint8_t threshold) {
  if (n < 128) return NonEmptyBlocksSse2(row, n, threshold);
  const __m256i level = _mm256_set1_epi8(static_cast<char>(threshold));
  uint64_t blocks = 0;
  int i = 0, k = 0;
  for (; i + 128 <= n; i += 128, ++k) {
    const auto* p = reinterpret_cast<const __m256i*>(row + i);
    const __m256i m =
        _mm256_max_epu8(_mm256_max_epu8(_mm256_loadu_si256(p), _mm256_loadu_si256(p + 1)),
                        _mm256_max_epu8(_mm256_loadu_si256(p + 2), _mm256_loadu_si256(p + 3)));
    blocks |= static_cast<uint64_t>(Above32(m, level) != 0) << k;
  }
  if (i < n) {  // the last 128 bytes, overlapping the block before
    const auto* p = reinterpret_cast<const __m256i*>(row + n - 128);
    const __m256i m =
        _mm256_max_epu8(_mm256_max_epu8(_mm256_loadu_si256(p), _mm256_loadu_si256(p + 1)),
                        _mm256_max_epu8(_mm256_loadu_si256(p + 2), _mm256_loadu_si256(p + 3)));
    blocks |= static_cast<uint64_t>(Above32(m, level) != 0) << k;
  }
  return blocks;
}
#endif

using NonEmptyBlocksFn = uint64_t (*)(const uint8_t*, int, uint8_t);

NonEmptyBlocksFn ChooseNonEmptyBlocks() {
#ifdef MOCAP_HAVE_AVX2
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) return NonEmptyBlocksAvx2;
#endif
  return NonEmptyBlocksSse2;
}

const NonEmptyBlocksFn kNonEmptyBlocks = ChooseNonEmptyBlocks();

uint64_t NonEmptyBlocks(const uint8_t* row, int n, uint8_t threshold) {
  return kNonEmptyBlocks(row, n, threshold);
}

using FindFirstAboveFn = int (*)(const uint8_t*, int, uint8_t);

FindFirstAboveFn ChooseFindFirstAbove() {
#ifdef MOCAP_HAVE_AVX2
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) return FindFirstAboveAvx2;
#endif
  return FindFirstAboveSse2;
}

}  // namespace

int FindFirstAbove(const uint8_t* row, int n, uint8_t threshold) {
  static const FindFirstAboveFn find = ChooseFindFirstAbove();
  return find(row, n, threshold);
}

}  // namespace mocap
