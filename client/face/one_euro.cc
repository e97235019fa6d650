#include "client/face/one_euro.h"

#include <cmath>

namespace mocap {
namespace {

// Exponential smoothing factor of a first-order low-pass at `cutoff_hz` over `dt_s`.
double Alpha(double cutoff_hz, double dt_s) {
  const double tau = 1.0 / (2 * M_PI * cutoff_hz);
  return 1.0 / (1.0 + tau / dt_s);
}

}  // namespace

double OneEuroFilter::Filter(double value, double t_s) {
  if (!has_last_) {
    has_last_ = true;
    last_t_s_ = t_s;
    last_value_ = value;
    last_derivative_ = 0;
    return value;
  }
  const double dt_s = t_s - last_t_s_;
  if (!(dt_s > 0)) return last_value_;
  const double derivative = (value - last_value_) / dt_s;
  const double a_d = Alpha(options_.d_cutoff_hz, dt_s);
  last_derivative_ = a_d * derivative + (1 - a_d) * last_derivative_;
  const double cutoff = options_.min_cutoff_hz + options_.beta * std::abs(last_derivative_);
  const double a = Alpha(cutoff, dt_s);
  last_value_ = a * value + (1 - a) * last_value_;
  last_t_s_ = t_s;
  return last_value_;
}

std::vector<std::optional<cv::Point2f>> SmoothTrack(
    const std::vector<std::optional<cv::Point2f>>& track, const std::vector<double>& time_s,
    const OneEuroOptions& options) {
  OneEuroFilter x(options), y(options);
  std::vector<std::optional<cv::Point2f>> out(track.size());
  for (size_t f = 0; f < track.size(); ++f) {
    if (!track[f]) {
      x.Reset();
      y.Reset();
      continue;
    }
    out[f] = cv::Point2f(static_cast<float>(x.Filter(track[f]->x, time_s[f])),
                         static_cast<float>(y.Filter(track[f]->y, time_s[f])));
  }
  return out;
}

}  // namespace mocap
