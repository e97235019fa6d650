#include "client/face/head_compensation.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace mocap {

HeadCompensation::HeadCompensation(const std::vector<FaceMarker>& markers) {
  for (int m = 0; m < static_cast<int>(markers.size()); ++m) {
    if (!markers[m].rigid) continue;
    rigid_.push_back(m);
    reference_px_.push_back(markers[m].first_px);
  }
}

std::vector<std::optional<cv::Point2f>> HeadCompensation::Compensate(
    const std::vector<std::optional<cv::Point2f>>& image_px) {
  if (!Enabled()) return image_px;
  if (!reference_tracked_) {
    for (size_t i = 0; i < rigid_.size(); ++i) {
      if (image_px[rigid_[i]]) reference_px_[i] = *image_px[rigid_[i]];
    }
    reference_tracked_ = true;
  }
  std::vector<cv::Point2f> from, to;
  for (size_t i = 0; i < rigid_.size(); ++i) {
    if (!image_px[rigid_[i]]) continue;
    from.push_back(reference_px_[i]);
    to.push_back(*image_px[rigid_[i]]);
  }
  std::vector<std::optional<cv::Point2f>> lost(image_px.size());
  if (from.size() < 2) return lost;
  // LMEDS would discard points; with 2..N known markers plain least squares is what we want,
  // which estimateAffinePartial2D does with RANSAC and a huge threshold (every point an inlier).
  const cv::Mat head = cv::estimateAffinePartial2D(from, to, cv::noArray(), cv::RANSAC, 1e9);
  if (head.empty()) return lost;
  cv::Mat inverse;
  cv::invertAffineTransform(head, inverse);
  std::vector<std::optional<cv::Point2f>> out(image_px.size());
  for (size_t m = 0; m < image_px.size(); ++m) {
    if (!image_px[m]) continue;
    const cv::Point2f p = *image_px[m];
    out[m] =
        cv::Point2f(static_cast<float>(inverse.at<double>(0, 0) * p.x +
                                       inverse.at<double>(0, 1) * p.y + inverse.at<double>(0, 2)),
                    static_cast<float>(inverse.at<double>(1, 0) * p.x +
                                       inverse.at<double>(1, 1) * p.y + inverse.at<double>(1, 2)));
  }
  return out;
}

}  // namespace mocap
