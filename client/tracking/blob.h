// Blob primitives of the tracker and the detector: a visit map that never needs clearing, a
// scanline flood fill that computes the intensity-weighted centroid while it labels, a
// concentric ring search, and a vectorized "first byte above the threshold" row scan.
//
// Units and frames: pixels as in common/camera/camera.h (origin at the centre of the top-left
// pixel, x right, y down). Images are 8-bit grey (CV_8UC1); a pixel is foreground when its grey
// level is strictly greater than the threshold. The centroid of a small blob (up to 400 px) is
// weighted by grey minus the local background (the darkest pixel of its 1-pixel ring) over the
// blob and the ring's pixels below the threshold, so that the dim anti-aliased edge counts; a
// bigger blob's by (grey - threshold) of its pixels. All on the grey image (no binary image).
// Connectivity: 8-connected.
//
// Threading: VisitMap and BlobScratch are bound to one thread; the free functions are reentrant.
// Failure: nothing here fails on image content; contracts (image type, sizes) are MOCAP_CHECKed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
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

// Per-pixel labels of the blobs of the current frame, without a per-frame clear: a frame starts
// at a base stamp, each blob gets the next stamp, and a pixel belongs to this frame's blob
// (stamp - base - 1) when its stamp is greater than the base. Clears itself only when the 32-bit
// stamp would wrap (every ~4e9 blobs).
class VisitMap {
 public:
  // Allocates (and clears) when the size changes; otherwise keeps the labels.
  void Resize(int width, int height);
  // Invalidates every label of the previous frame. Call once per frame.
  void BeginFrame();
  // Stamp for the next blob of this frame; its index is NumBlobs() - 1 afterwards.
  uint32_t NewStamp();
  int NumBlobs() const { return static_cast<int>(next_ - base_); }

  bool Visited(int x, int y) const { return rows_[y][x] > base_; }
  // Index (in this frame's order) of the blob that owns (x, y); call only when Visited.
  int BlobIndex(int x, int y) const { return static_cast<int>(rows_[y][x] - base_ - 1); }
  uint32_t* Row(int y) { return rows_[y]; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  std::vector<uint32_t> stamps_;
  std::vector<uint32_t*> rows_;
  int width_ = 0, height_ = 0;
  uint32_t base_ = 0, next_ = 0;
};

// Reusable stack of the flood fill (kept to avoid allocating per blob).
struct BlobScratch {
  std::vector<Eigen::Vector2i> seeds;
};

// Labels the 8-connected foreground region containing (seed_x, seed_y) with a new stamp of
// `visits` and returns its statistics. Precondition: the seed is foreground and not visited.
Blob FloodFillBlob(const cv::Mat& grey, uint8_t threshold, int seed_x, int seed_y, VisitMap* visits,
                   BlobScratch* scratch);

// Searches outward from `centre_px` in concentric square rings (radius 0, 1, ... `max_radius`)
// for a foreground pixel; within the first ring that has one, returns the one nearest to
// `centre_px`. Pixels outside the image are skipped. When `skip_claimed` is given, pixels that
// belong to a visited blob whose entry in it is true are skipped as well.
std::optional<Eigen::Vector2i> RingSearch(const cv::Mat& grey, uint8_t threshold,
                                          const Eigen::Vector2d& centre_px, int max_radius,
                                          const VisitMap* visits = nullptr,
                                          const std::vector<char>* skip_claimed = nullptr);

// Offset of the first byte of row[0, n) greater than `threshold`, or -1. SSE2, 128 bytes a step.
int FindFirstAbove(const uint8_t* row, int n, uint8_t threshold);

}  // namespace mocap
