// The full-frame blob detector: every marker-like blob of a frame, for initialization, for
// re-acquiring lost markers and for the unlabelled blobs a client sends with every frame.
//
// One streaming pass over the frame (BlobLabeller::LabelFrame): rows are scanned for foreground
// bytes with a vectorized test (FindFirstAbove, 128 bytes a step, then 64-byte bit masks), the
// runs found are joined to the previous row's by union-find, and a blob is finished on the first
// row without any of its pixels, while its rows are still in cache. No per-pixel label map and
// nothing allocated per frame once warmed up. Blobs are kept when their area and shape are within
// the limits: area in [min_area_px, max_area_px], fill ratio (area over bounding box) >=
// min_fill_ratio, bounding-box aspect <= max_aspect, and (if reject_border) not touching the image
// border, where a centroid would be cut off and biased. Output in raster order of each blob's
// first pixel.
//
// Units: pixels (see blob.h). Threading: a BlobDetector is bound to one thread.
// Failure: none on image content; a non-CV_8UC1 image is a contract violation (MOCAP_CHECK).
#pragma once

#include <vector>

#include "client/tracking/blob.h"

namespace mocap {

struct DetectorOptions {
  int min_area_px = 2;
  int max_area_px = 5000;
  double min_fill_ratio = 0.3;
  double max_aspect = 3.0;
  bool reject_border = true;
};

bool BlobWithinLimits(const Blob& blob, const DetectorOptions& options);

// Appends to `blobs` every accepted blob of `grey` that holds no pixel of `known` (may be null:
// the blobs a tracker already found this frame, so that they are not reported twice).
void DetectBlobsInto(const cv::Mat& grey, uint8_t threshold, const DetectorOptions& options,
                     const FrameBlobs* known, BlobLabeller* labeller, std::vector<Blob>* blobs);

// Owns its labeller: no allocation per frame once warmed up.
class BlobDetector {
 public:
  explicit BlobDetector(DetectorOptions options = {}) : options_(options) {}
  const std::vector<Blob>& Detect(const cv::Mat& grey, uint8_t threshold);
  const DetectorOptions& options() const { return options_; }

 private:
  DetectorOptions options_;
  BlobLabeller labeller_;
  std::vector<Blob> blobs_;
};

}  // namespace mocap
