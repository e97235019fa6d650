// Colour-marker tracking for facial capture: one hue histogram per marker, CamShift on the HSV
// back-projection of each marker's own histogram.
//
// Init takes the first colour frame and each marker's first position: the marker's histogram is
// built from a (2*sample_radius_px+1)^2 window around that point (pixels with enough saturation
// and value only); hue bins holding less than `min_bin_fraction` of the peak are dropped, so a
// little skin around a small marker does not enter its histogram. Track runs CamShift from the
// marker's last window; the position is the centre of the tracked region (RotatedRect centre).
// A marker is lost for a frame when the back-projection mass in its window is below
// `min_mass_fraction` of its first-frame mass, or its centre leaves the frame; a lost marker keeps
// searching from its last window (it is found again when it comes back near there).
// Sub-pixel centre: CamShift rounds its own centre to whole pixels, so the reported centre is the
// saturation-weighted centroid, in CamShift's final window, of the pixels whose hue falls in the
// marker's histogram widened by one bin (this also evens out anti-aliased and JPEG-blurred rims).
//
// Units and frames: image pixels, x right, y down. Frames are BGR CV_8UC3.
// Threading: one instance per thread.
// Failure: Init returns an Error naming the marker when its sample window is outside the frame
// or holds no coloured pixel (a marker on a grey or black spot cannot be tracked by hue).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "client/face/face_markers.h"
#include "common/util/status.h"

namespace mocap {

struct FaceTrackerOptions {
  int sample_radius_px = 4;    // histogram window half size
  int initial_window_px = 24;  // CamShift's first window (side)
  int hue_bins = 30;
  int min_saturation = 140;  // mask of the histogram and back-projection
  int min_value = 40;
  double min_bin_fraction = 0.25;  // hue bins below this fraction of the peak are dropped
  double min_mass_fraction = 0.3;  // lost below this fraction of the first-frame mass
};

class FaceTracker {
 public:
  explicit FaceTracker(FaceTrackerOptions options = {}) : options_(options) {}

  Status Init(const cv::Mat& first_bgr, const std::vector<FaceMarker>& markers);
  // Image position of every marker in `bgr` (same order as Init); nullopt where lost.
  std::vector<std::optional<cv::Point2f>> Track(const cv::Mat& bgr);

  int marker_count() const { return static_cast<int>(states_.size()); }
  // The marker's current CamShift window (image pixels), for drawing.
  cv::Rect window(int marker) const { return states_[marker].window; }
  // The saturation/value mask of histograms and back-projections (the "Trackbar" sliders); takes
  // effect at the next Init (histograms) and Track (back-projections).
  void SetMask(int min_saturation, int min_value) {
    options_.min_saturation = min_saturation;
    options_.min_value = min_value;
  }
  const FaceTrackerOptions& options() const { return options_; }

 private:
  struct MarkerState {
    std::string name;
    cv::Mat histogram;         // hue, CV_32F, 0..255: CamShift's back-projection
    cv::Mat centre_histogram;  // its bins widened by one: the sub-pixel centre's pixels
    cv::Rect window;
    double first_mass = 0;
  };
  cv::Mat Mask(const cv::Mat& hsv) const;
  cv::Mat BackProject(const cv::Mat& hsv, const cv::Mat& mask, const cv::Mat& histogram) const;
  std::optional<cv::Point2f> TrackOne(MarkerState& state, const cv::Mat& hsv,
                                      const cv::Mat& mask) const;

  FaceTrackerOptions options_;
  std::vector<MarkerState> states_;
};

}  // namespace mocap
