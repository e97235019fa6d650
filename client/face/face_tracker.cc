#include "client/face/face_tracker.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace mocap {
namespace {

cv::Rect CentredRect(cv::Point2f centre, int side) {
  return {cvRound(centre.x - side / 2.0), cvRound(centre.y - side / 2.0), side, side};
}

double Mass(const cv::Mat& back_projection, const cv::Rect& window) {
  const cv::Rect inside = window & cv::Rect(0, 0, back_projection.cols, back_projection.rows);
  if (inside.area() == 0) return 0;
  return cv::sum(back_projection(inside))[0] / 255.0;
}

// CamShift rounds its RotatedRect centre to whole pixels, and a hue bin cuts a marker's
// anti-aliased (or JPEG-blurred) rim unevenly. The centre of the tracked region is therefore the
// centroid, over CamShift's final window plus a margin, of the saturation of the pixels whose hue
// is in the marker's histogram widened by one bin each side (`centre_weight`: 0/255 per pixel).
cv::Point2f SubPixelCentre(const cv::Mat& centre_weight, const cv::Mat& saturation,
                           const cv::Rect& window) {
  constexpr int kMarginPx = 2;
  const cv::Rect area = cv::Rect(window.x - kMarginPx, window.y - kMarginPx,
                                 window.width + 2 * kMarginPx, window.height + 2 * kMarginPx) &
                        cv::Rect(0, 0, centre_weight.cols, centre_weight.rows);
  cv::Mat weight;
  saturation(area).copyTo(weight, centre_weight(area));
  const cv::Moments m = cv::moments(weight);
  if (m.m00 <= 0) return {area.x + area.width / 2.0f, area.y + area.height / 2.0f};
  // Pixel centres are at integer coordinates (pixel (0,0) covers -0.5..0.5).
  return {static_cast<float>(area.x + m.m10 / m.m00), static_cast<float>(area.y + m.m01 / m.m00)};
}

// The histogram's non-zero bins and their neighbours, as 255 (hue wraps at 180).
cv::Mat WidenedBins(const cv::Mat& histogram) {
  const int n = histogram.rows;
  cv::Mat wide(histogram.size(), CV_32F, cv::Scalar(0));
  for (int b = 0; b < n; ++b) {
    if (histogram.at<float>(b) <= 0) continue;
    for (int d = -1; d <= 1; ++d) wide.at<float>((b + d + n) % n) = 255;
  }
  return wide;
}

}  // namespace

cv::Mat FaceTracker::Mask(const cv::Mat& hsv) const {
  cv::Mat mask;
  cv::inRange(hsv, cv::Scalar(0, options_.min_saturation, options_.min_value),
              cv::Scalar(180, 256, 256), mask);
  return mask;
}

cv::Mat FaceTracker::BackProject(const cv::Mat& hsv, const cv::Mat& mask,
                                 const cv::Mat& histogram) const {
  const int channels[] = {0};
  const float hue_range[] = {0, 180};
  const float* ranges[] = {hue_range};
  cv::Mat back_projection;
  cv::calcBackProject(&hsv, 1, channels, histogram, back_projection, ranges);
  back_projection &= mask;
  return back_projection;
}

Status FaceTracker::Init(const cv::Mat& first_bgr, const std::vector<FaceMarker>& markers) {
  states_.clear();
  cv::Mat hsv;
  cv::cvtColor(first_bgr, hsv, cv::COLOR_BGR2HSV);
  const cv::Mat mask = Mask(hsv);
  const cv::Rect frame(0, 0, first_bgr.cols, first_bgr.rows);
  const int channels[] = {0};
  const int bins[] = {options_.hue_bins};
  const float hue_range[] = {0, 180};
  const float* ranges[] = {hue_range};
  for (const FaceMarker& marker : markers) {
    const cv::Rect sample = CentredRect(marker.first_px, 2 * options_.sample_radius_px + 1);
    if ((sample & frame) != sample) {
      return Error{"marker '" + marker.name + "': its sample window is outside the first frame"};
    }
    const cv::Mat roi_hsv = hsv(sample);
    const cv::Mat roi_mask = mask(sample);
    if (cv::countNonZero(roi_mask) == 0) {
      return Error{"marker '" + marker.name +
                   "': no coloured pixel around its position (grey, dark or white spot)"};
    }
    MarkerState state;
    state.name = marker.name;
    cv::calcHist(&roi_hsv, 1, channels, roi_mask, state.histogram, 1, bins, ranges);
    double peak = 0;
    cv::minMaxLoc(state.histogram, nullptr, &peak);
    cv::threshold(state.histogram, state.histogram, options_.min_bin_fraction * peak, 0,
                  cv::THRESH_TOZERO);
    cv::normalize(state.histogram, state.histogram, 0, 255, cv::NORM_MINMAX);
    state.centre_histogram = WidenedBins(state.histogram);
    state.window = CentredRect(marker.first_px, options_.initial_window_px) & frame;
    state.first_mass = Mass(BackProject(hsv(state.window), mask(state.window), state.histogram),
                            cv::Rect(0, 0, state.window.width, state.window.height));
    states_.push_back(state);
  }
  // Settle every window on the first frame so the first Track starts from converged windows.
  for (MarkerState& state : states_) {
    TrackOne(state, hsv, mask);
    const cv::Rect around = state.window & frame;
    state.first_mass =
        std::max(state.first_mass, Mass(BackProject(hsv(around), mask(around), state.histogram),
                                        cv::Rect(0, 0, around.width, around.height)));
  }
  return OkStatus();
}

std::optional<cv::Point2f> FaceTracker::TrackOne(MarkerState& state, const cv::Mat& hsv,
                                                 const cv::Mat& mask) const {
  // Back-project only around the last window: CamShift cannot travel further in one frame.
  const cv::Rect frame(0, 0, hsv.cols, hsv.rows);
  const int pad = std::max({state.window.width, state.window.height, options_.initial_window_px});
  const cv::Rect search = cv::Rect(state.window.x - pad, state.window.y - pad,
                                   state.window.width + 2 * pad, state.window.height + 2 * pad) &
                          frame;
  if (search.area() == 0) return std::nullopt;
  const cv::Mat back_projection = BackProject(hsv(search), mask(search), state.histogram);
  const cv::Point offset = search.tl();
  cv::Rect window = (state.window - offset) & cv::Rect(0, 0, search.width, search.height);
  if (Mass(back_projection, window) < options_.min_mass_fraction * state.first_mass) {
    return std::nullopt;
  }
  const cv::TermCriteria criteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 20, 0.05);
  const cv::RotatedRect region = cv::CamShift(back_projection, window, criteria);
  if (window.area() == 0 || region.size.area() <= 0) return std::nullopt;
  state.window = (window + offset) & frame;
  cv::Mat saturation;
  cv::extractChannel(hsv(search), saturation, 1);
  const cv::Point2f centre = SubPixelCentre(
      BackProject(hsv(search), mask(search), state.centre_histogram), saturation, window);
  if (Mass(back_projection, window) < options_.min_mass_fraction * state.first_mass) {
    return std::nullopt;
  }
  const cv::Point2f in_frame(centre.x + offset.x, centre.y + offset.y);
  if (!frame.contains(cv::Point(cvFloor(in_frame.x + 0.5f), cvFloor(in_frame.y + 0.5f)))) {
    return std::nullopt;
  }
  return in_frame;
}

std::vector<std::optional<cv::Point2f>> FaceTracker::Track(const cv::Mat& bgr) {
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  const cv::Mat mask = Mask(hsv);
  std::vector<std::optional<cv::Point2f>> positions;
  positions.reserve(states_.size());
  for (MarkerState& state : states_) {
    positions.push_back(TrackOne(state, hsv, mask));
  }
  return positions;
}

}  // namespace mocap
