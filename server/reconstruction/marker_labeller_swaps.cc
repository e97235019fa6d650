// MarkerLabeller::ExchangeSwapped: two measured markers that each fit the other's rigid
// partners (bones included) better than their own took each other's blobs (see
// marker_labeller.h). Units: metres.
#include <cmath>
#include <utility>

#include "server/reconstruction/marker_labeller.h"

namespace mocap {

MarkerLabeller::SwapCost MarkerLabeller::CostAgainstPartners(
    const Frame3D& frame, size_t m, size_t other, const Eigen::Vector3d& as_is_m,
    const Eigen::Vector3d& exchanged_m) const {
  SwapCost cost;
  for (size_t p = 0; p < frame.markers.size(); ++p) {
    if (p == m || p == other || !frame.markers[p].position_m) continue;
    const auto tolerance = PairTolerance(m, p);
    if (!tolerance) continue;
    const PairDistance& pair = pair_distances_[PairIndex(m, p)];
    const Eigen::Vector3d& x_p = *frame.markers[p].position_m;
    const double as_is = std::abs((as_is_m - x_p).norm() - pair.mean_m);
    const double exchanged = std::abs((exchanged_m - x_p).norm() - pair.mean_m);
    ++cost.partners;
    cost.as_is_m += as_is;
    cost.exchanged_m += exchanged;
    cost.exchanged_breaks |= exchanged > *tolerance;
  }
  return cost;
}

int MarkerLabeller::ExchangeSwapped(Frame3D* frame) {
  if (options_.swap_min_gain_m <= 0 || pair_stride_ < frame->markers.size()) return 0;
  int exchanged = 0;
  auto& markers = frame->markers;
  for (size_t m = 0; m < markers.size(); ++m) {
    for (size_t n = m + 1; n < markers.size() && markers[m].position_m; ++n) {
      if (!markers[n].position_m) continue;
      const Eigen::Vector3d x_m = *markers[m].position_m, x_n = *markers[n].position_m;
      if ((x_m - x_n).norm() > options_.swap_max_distance_m) continue;
      const SwapCost cost_m = CostAgainstPartners(*frame, m, n, x_m, x_n);
      const SwapCost cost_n = CostAgainstPartners(*frame, n, m, x_n, x_m);
      if (cost_m.partners == 0 || cost_n.partners == 0) continue;
      if (cost_m.exchanged_breaks || cost_n.exchanged_breaks) continue;
      if (cost_m.as_is_m - cost_m.exchanged_m < options_.swap_min_gain_m ||
          cost_n.as_is_m - cost_n.exchanged_m < options_.swap_min_gain_m)
        continue;
      std::swap(markers[m], markers[n]);
      if (distrusted_.size() < markers.size()) distrusted_.resize(markers.size(), false);
      distrusted_[m] = distrusted_[n] = true;  // found again: new segments, velocities kept
      ++exchanged;
    }
  }
  return exchanged;
}

}  // namespace mocap
