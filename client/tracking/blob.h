// Blob primitives of the tracker and the detector: a labeller of 8-connected foreground regions
// (the blob holding a seed, on a window around it grown until the blob fits; or every blob of a
// frame, from one vectorized scan), the index of a frame's blobs found so far, a concentric ring
// search, and a vectorized "first byte above the threshold" row scan.
//
// Units and frames: pixels as in common/camera/camera.h (origin at the centre of the top-left
// pixel, x right, y down). Images are 8-bit grey (CV_8UC1); a pixel is foreground when its grey
// level is strictly greater than the threshold. The centroid of a small blob (up to 400 px) is
// weighted by grey minus the local background (the darkest pixel of its 1-pixel ring) over the
// blob and the ring's pixels below the threshold, so that the dim anti-aliased edge counts; a
// bigger blob's by (grey - threshold) of its pixels. All on the grey image (no binary image, no
// per-pixel label map: labels live on bit masks or runs of the blob's window, so the work and the
// memory touched follow the blobs, not the frame's area). Connectivity: 8-connected.
//
// Threading: BlobLabeller and FrameBlobs are bound to one thread; the free functions are
// reentrant. Failure: nothing here fails on image content; contracts (image type, a foreground
// seed) are MOCAP_CHECKed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <utility>
#include <vector>

namespace mocap {

struct Blob {
  Eigen::Vector2d centroid_px{0, 0};               // intensity-weighted (see above)
  int area_px = 0;                                 // number of foreground pixels
  int64_t mass = 0;                                // sum of (grey - threshold)
  int min_x = 0, min_y = 0, max_x = 0, max_y = 0;  // bounding box, inclusive
  bool touches_border = false;  // some pixel lies on the image's outer row or column

  int BoxWidth() const { return max_x - min_x + 1; }
  int BoxHeight() const { return max_y - min_y + 1; }
  // area / bounding-box area: about pi/4 for a disc, lower for crosses, rings, diagonal streaks.
  double FillRatio() const;
  // Longer over shorter bounding-box side, >= 1.
  double Aspect() const;
};

// A maximal horizontal run of foreground pixels: row y, columns x0..x1 inclusive.
struct BlobRun {
  int y = 0, x0 = 0, x1 = 0;
};

// The blobs found so far in one frame, by index (in the order added), with their pixels (a bit
// mask per row for blobs up to 64 px wide, else runs), so that a pixel can be traced to the blob
// that holds it. Find() first looks at a 64x64 grid of 32-pixel cells marking where the blobs'
// boxes lie (most lookups are of pixels in no box), then checks boxes and rows: O(blobs) per
// call at worst, for the tens to hundreds of markers of a frame.
class FrameBlobs {
 public:
  void Clear();
  // `runs`: the blob's runs in raster order. Returns its index.
  int Add(const Blob& blob, const std::vector<BlobRun>& runs);
  // `rows`: BoxHeight() masks, row min_y first, bit i = column min_x + i (BoxWidth() <= 64).
  int AddRows(const Blob& blob, const uint64_t* rows);
  // Index of the blob holding pixel (x, y), or -1.
  int Find(int x, int y) const;
  bool Holds(int b, int x, int y) const;  // blob b holds pixel (x, y)
  int size() const { return static_cast<int>(blobs_.size()); }
  const Blob& operator[](int i) const { return blobs_[i]; }

 private:
  struct Shape {
    int first_row = -1;              // into rows_, or -1: runs
    int first_run = 0, end_run = 0;  // into runs_
  };
  static constexpr int kCellShift = 5, kGridCells = 64;  // 32-pixel cells, 2048 x 2048 pixels
  void MarkBox(const Blob& blob);
  std::vector<Blob> blobs_;
  std::vector<Shape> shapes_;
  std::vector<uint64_t> rows_;
  std::vector<BlobRun> runs_;
  uint64_t grid_[kGridCells] = {};  // bit cx of grid_[cy]: some box covers the cell
  bool off_grid_ = false;           // a box reaches past the grid: Find() checks every box
};

// Labels 8-connected foreground regions and computes their statistics and centroids. A window up
// to 64 px wide is one foreground bit mask per row (16-byte compares), filled from the seed with
// bit operations; a wider one, and the whole frame, run by run (union-find on runs). Keeps its
// buffers between calls: no allocation per frame once warmed up.
class BlobLabeller {
 public:
  // The whole blob holding (seed_x, seed_y), which must be foreground. Labels `first_window`
  // (clipped to the image; an empty one means 8 px around the seed; it is extended to hold the
  // seed) and, while the blob reaches the window's edge inside the image, a larger one: only
  // about the blob's own rows are read when the window fits it.
  Blob BlobAt(const cv::Mat& grey, uint8_t threshold, int seed_x, int seed_y,
              cv::Rect first_window = {});
  // The last BlobAt's blob with its pixels into `blobs`; returns its index there.
  int AddLastBlobTo(FrameBlobs* blobs) const;
  // The last BlobAt's runs, in raster order.
  std::vector<BlobRun> LastBlobRuns() const;

  // Every blob of the frame, in raster order of its first pixel, in one streaming pass: rows are
  // scanned for foreground (FindFirstAbove, then 64-byte bit masks), runs are joined to the
  // previous row's by union-find, and a blob is finished (measured while its rows are still in
  // cache) on the first row without any of its pixels. Blobs holding a pixel of `known` (may be
  // null) are skipped; so are those for which `accept` (may be empty; given the blob's area, box
  // and border flag, before its mass and centroid are measured) returns false. Appends to
  // `blobs`.
  using Accept = std::function<bool(const Blob&)>;
  void LabelFrame(const cv::Mat& grey, uint8_t threshold, const FrameBlobs* known,
                  const Accept& accept, std::vector<Blob>* blobs);

 private:
  struct Node {  // per run; a root run holds its whole region's area and box
    int parent = 0;
    int last_y = 0;  // last row with a run of the region (roots)
    int area = 0;
    int min_x = 0, max_x = 0, min_y = 0, max_y = 0;
    bool done = false;
  };
  void Begin(const cv::Mat& grey, uint8_t threshold, cv::Rect window);
  void LabelRows(bool stream);
  void FinishRowsAbove(int y);
  void Finish(int root);
  void ScanRow(int y);
  void ScanRowRuns(int y, uint64_t first_blocks);
  void AddRun(int y, int x0, int x1);
  void ConnectRows(int prev_begin, int prev_end, int cur_begin, int cur_end);
  int Find(int run);
  void Union(int a, int b);
  void Attach(int prev, int cur);
  int RunAt(int x, int y) const;
  Blob MakeBlob(const Node& region) const;
  void MeasureSmall(int root, Blob* blob);
  void MeasureLarge(int root, Blob* blob);
  bool TouchesWindowEdge(const Node& region) const;
  // Windows up to 64 px wide: one foreground bit mask per row and a bit-parallel fill.
  Node FillBits(int seed_x, int seed_y);
  Blob BlobFromBits(const Node& region);

  const cv::Mat* grey_ = nullptr;
  uint8_t threshold_ = 0;
  cv::Rect window_;
  std::vector<BlobRun> runs_;
  std::vector<Node> nodes_;
  std::vector<int> row_begin_;  // runs of window row r: runs_[row_begin_[r], row_begin_[r + 1])
  // BlobAt's last blob: its runs (wide windows), or its rows of blob_bits_ (bit windows).
  Blob last_blob_;
  bool last_from_bits_ = false;
  std::vector<BlobRun> blob_runs_;
  std::vector<uint64_t> fg_bits_, blob_bits_;  // per window row, bit i = column window_.x + i
  bool window_has_others_ = false;  // FillBits: foreground of other regions next to the blob's rows
  mutable std::vector<uint64_t> shifted_rows_;
  // LabelFrame's state.
  const FrameBlobs* known_ = nullptr;
  const Accept* accept_ = nullptr;
  std::vector<std::pair<int, Blob>> finished_;  // (root run, blob)
};

// Searches outward from `centre_px` in concentric square rings (radius 0, 1, ... `max_radius`)
// for a foreground pixel; within the first ring that has one, returns the one nearest to
// `centre_px`. Pixels outside the image are skipped. When `skip_claimed` is given, pixels that
// belong to a blob of `blobs` whose entry in it is true are skipped as well.
std::optional<Eigen::Vector2i> RingSearch(const cv::Mat& grey, uint8_t threshold,
                                          const Eigen::Vector2d& centre_px, int max_radius,
                                          const FrameBlobs* blobs = nullptr,
                                          const std::vector<char>* skip_claimed = nullptr);

// Offset of the first byte of row[0, n) greater than `threshold`, or -1. 128 bytes a step: AVX2
// where the processor has it (chosen once, at the first call), else SSE2.
int FindFirstAbove(const uint8_t* row, int n, uint8_t threshold);

}  // namespace mocap
