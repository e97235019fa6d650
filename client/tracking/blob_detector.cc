#include "client/tracking/blob_detector.h"

#include "common/util/check.h"

namespace mocap {

bool BlobWithinLimits(const Blob& blob, const DetectorOptions& options) {
  if (blob.area_px < options.min_area_px || blob.area_px > options.max_area_px) return false;
  if (options.reject_border && blob.touches_border) return false;
  return blob.FillRatio() >= options.min_fill_ratio && blob.Aspect() <= options.max_aspect;
}

void DetectBlobsInto(const cv::Mat& grey, uint8_t threshold, const DetectorOptions& options,
                     VisitMap* visits, BlobScratch* scratch, std::vector<Blob>* blobs) {
  MOCAP_CHECK(grey.type() == CV_8UC1);
  MOCAP_CHECK(visits->width() == grey.cols && visits->height() == grey.rows);
  const int width = grey.cols;
  for (int y = 0; y < grey.rows; ++y) {
    const uint8_t* row = grey.ptr<uint8_t>(y);
    int x = 0;
    while (x < width) {
      const int hit = FindFirstAbove(row + x, width - x, threshold);
      if (hit < 0) break;
      x += hit;
      if (!visits->Visited(x, y)) {
        const Blob blob = FloodFillBlob(grey, threshold, x, y, visits, scratch);
        if (BlobWithinLimits(blob, options)) blobs->push_back(blob);
      }
      while (x < width && row[x] > threshold) ++x;  // the rest of this run is labelled
    }
  }
}

const std::vector<Blob>& BlobDetector::Detect(const cv::Mat& grey, uint8_t threshold) {
  visits_.Resize(grey.cols, grey.rows);
  visits_.BeginFrame();
  blobs_.clear();
  DetectBlobsInto(grey, threshold, options_, &visits_, &scratch_, &blobs_);
  return blobs_;
}

}  // namespace mocap
