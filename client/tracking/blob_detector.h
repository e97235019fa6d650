// The full-frame blob detector: every marker-like blob of a frame, for initialization and for
// re-acquiring lost markers.
//
// One pass over the frame finds rows' foreground bytes with a vectorized test on 64-byte chunks
// (FindFirstAbove); each new foreground run seeds a scanline flood fill (FloodFillBlob). Blobs are
// kept when their area and shape are within the limits: area in [min_area_px, max_area_px], fill
// ratio (area over bounding box) >= min_fill_ratio, bounding-box aspect <= max_aspect, and (if
// reject_border) not touching the image border, where a centroid would be cut off and biased.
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

// Appends to `blobs` every accepted blob of `grey` whose pixels are not already labelled in
// `visits` this frame (so a tracker's blobs are not found twice). Labels every foreground pixel
// it reaches, accepted or not. `visits` must have the image's size.
void DetectBlobsInto(const cv::Mat& grey, uint8_t threshold, const DetectorOptions& options,
                     VisitMap* visits, BlobScratch* scratch, std::vector<Blob>* blobs);

// Owns its visit map and scratch: no allocation per frame once sized.
class BlobDetector {
 public:
  explicit BlobDetector(DetectorOptions options = {}) : options_(options) {}
  const std::vector<Blob>& Detect(const cv::Mat& grey, uint8_t threshold);
  const DetectorOptions& options() const { return options_; }

 private:
  DetectorOptions options_;
  VisitMap visits_;
  BlobScratch scratch_;
  std::vector<Blob> blobs_;
};

}  // namespace mocap
