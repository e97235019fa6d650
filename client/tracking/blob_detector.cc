#include "client/tracking/blob_detector.h"

#include "common/util/check.h"

namespace mocap {

bool BlobWithinLimits(const Blob& blob, const DetectorOptions& options) {
  if (blob.area_px < options.min_area_px || blob.area_px > options.max_area_px) return false;
  if (options.reject_border && blob.touches_border) return false;
  return blob.FillRatio() >= options.min_fill_ratio && blob.Aspect() <= options.max_aspect;
}

void DetectBlobsInto(const cv::Mat& grey, uint8_t threshold, const DetectorOptions& options,
                     const FrameBlobs* known, BlobLabeller* labeller, std::vector<Blob>* blobs) {
  MOCAP_CHECK(grey.type() == CV_8UC1);
  const BlobLabeller::Accept within_limits = [&options](const Blob& blob) {
    return BlobWithinLimits(blob, options);
  };
  labeller->LabelFrame(grey, threshold, known, within_limits, blobs);
}

const std::vector<Blob>& BlobDetector::Detect(const cv::Mat& grey, uint8_t threshold) {
  blobs_.clear();
  DetectBlobsInto(grey, threshold, options_, /*known=*/nullptr, &labeller_, &blobs_);
  return blobs_;
}

}  // namespace mocap
