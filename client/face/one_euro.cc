#include "client/face/one_euro.h"

namespace mocap {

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
