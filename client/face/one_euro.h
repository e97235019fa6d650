// One-Euro filter (Casiez, Roussel, Vogel, CHI 2012; common/util/one_euro.h): a low-pass filter
// whose cutoff rises with the speed, so slow jitter is smoothed while fast motion keeps little lag.
//   cutoff_hz = min_cutoff_hz + beta * |filtered derivative|  (derivative low-passed at d_cutoff)
// Used by mocap-face --smooth on each coordinate of each marker, with the real frame times.
// A gap (a lost marker) restarts the filter at the next sample.
// Units: values in any unit, times in seconds, beta in 1/(unit) so that beta*speed is in Hz.
// Threading: one instance per thread. Failure: none (a non-increasing time repeats the last value).
#pragma once

#include <opencv2/core/types.hpp>
#include <optional>
#include <vector>

#include "common/util/one_euro.h"

namespace mocap {

struct OneEuroOptions {
  double min_cutoff_hz = 1.0;
  double beta = 0.05;
  double d_cutoff_hz = 1.0;
};

// The facial mode's filter on one coordinate (common/util/one_euro.h with N = 1).
class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroOptions o = {})
      : filter_({o.min_cutoff_hz, o.beta, o.d_cutoff_hz}) {}
  double Filter(double value, double t_s) {
    return filter_.Filter(OneEuro<1>::Vector(value), t_s)(0);
  }
  void Reset() { filter_.Reset(); }

 private:
  OneEuro<1> filter_;
};

// Smooths a whole track (one optional point per frame); nullopt frames stay nullopt and restart
// the filter.
std::vector<std::optional<cv::Point2f>> SmoothTrack(
    const std::vector<std::optional<cv::Point2f>>& track, const std::vector<double>& time_s,
    const OneEuroOptions& options);

}  // namespace mocap
