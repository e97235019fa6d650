// MarkerLabeller::ExchangeSwapped: two measured markers that each fit the other's rigid
// partners (bones included) better than their own took each other's blobs; and
// ExchangeMirroredTwins: twins that fit their mirror images' bones better exchanged (see
// marker_labeller.h). Units: metres.
#include <algorithm>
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

void MarkerLabeller::FindTwins() {
  twin_checks_.clear();
  const int count = static_cast<int>(mirror_.size());
  std::vector<std::vector<int>> partners(count);
  for (const Bone& bone : bones_) {
    if (bone.from < 0 || bone.to < 0 || bone.from >= count || bone.to >= count) continue;
    partners[bone.from].push_back(bone.to);
    partners[bone.to].push_back(bone.from);
  }
  const auto is_bone = [&](int m, int n) {
    return std::find(partners[m].begin(), partners[m].end(), n) != partners[m].end();
  };
  for (int a = 0; a < count; ++a) {
    for (int b = a + 1; b < count; ++b) {
      const int mirror_a = mirror_[a], mirror_b = mirror_[b];
      if (mirror_a < 0 || mirror_b < 0 || mirror_a == a || mirror_a == b || mirror_b == a ||
          mirror_b == b)
        continue;
      TwinCheck twins{a, b, mirror_a, mirror_b, {}, 0};
      for (const int p : partners[a]) {
        if (p == b || !is_bone(b, p)) continue;
        const int mirror_p = MirrorImage(p);
        if (is_bone(mirror_a, mirror_p) && is_bone(mirror_b, mirror_p))
          twins.partners.push_back({p, mirror_p});
      }
      if (!twins.partners.empty()) twin_checks_.push_back(std::move(twins));
    }
  }
}

std::optional<bool> MarkerLabeller::LooksExchanged(const TwinCheck& twins,
                                                   const Frame3D& frame) const {
  const auto& markers = frame.markers;
  const auto measured = [&](int m) {
    return static_cast<size_t>(m) < markers.size() && markers[m].position_m.has_value();
  };
  if (!measured(twins.a) || !measured(twins.b)) return std::nullopt;
  // Far apart, neither was ever on the other's blobs.
  if ((*markers[twins.a].position_m - *markers[twins.b].position_m).norm() >
      options_.swap_max_distance_m)
    return false;
  const int count = static_cast<int>(pair_stride_);
  double as_is_m = 0, exchanged_m = 0;
  bool used = false, fits = true;
  for (const auto& [p, mirror_p] : twins.partners) {
    if (!measured(p) || std::max({twins.mirror_a, twins.mirror_b, mirror_p}) >= count) continue;
    const PairDistance& image_a = pair_distances_[PairIndex(twins.mirror_a, mirror_p)];
    const PairDistance& image_b = pair_distances_[PairIndex(twins.mirror_b, mirror_p)];
    if (!SteadyLength(image_a) || !SteadyLength(image_b)) continue;
    const Eigen::Vector3d& x_p = *markers[p].position_m;
    const double a_m = (*markers[twins.a].position_m - x_p).norm();
    const double b_m = (*markers[twins.b].position_m - x_p).norm();
    as_is_m += std::abs(a_m - image_a.mean_m) + std::abs(b_m - image_b.mean_m);
    exchanged_m += std::abs(b_m - image_a.mean_m) + std::abs(a_m - image_b.mean_m);
    fits &= std::abs(b_m - image_a.mean_m) <= options_.bone_tolerance_m + 2 * image_a.deviation_m &&
            std::abs(a_m - image_b.mean_m) <= options_.bone_tolerance_m + 2 * image_b.deviation_m;
    used = true;
  }
  if (!used) return std::nullopt;
  return fits && as_is_m - exchanged_m >= options_.twin_swap_min_gain_m;
}

int MarkerLabeller::ExchangeMirroredTwins(Frame3D* frame) {
  if (options_.twin_swap_min_gain_m <= 0 || pair_stride_ < frame->markers.size()) return 0;
  std::vector<std::optional<bool>> looks(twin_checks_.size());
  for (size_t c = 0; c < twin_checks_.size(); ++c)
    looks[c] = LooksExchanged(twin_checks_[c], *frame);
  const auto images_look_exchanged = [&](const TwinCheck& twins) {
    for (size_t c = 0; c < twin_checks_.size(); ++c) {
      const TwinCheck& other = twin_checks_[c];
      if (std::minmax(other.a, other.b) == std::minmax(twins.mirror_a, twins.mirror_b))
        return looks[c] == true;
    }
    return false;
  };
  int exchanged = 0;
  for (size_t c = 0; c < twin_checks_.size(); ++c) {
    TwinCheck& twins = twin_checks_[c];
    if (!looks[c]) continue;
    if (!*looks[c] || images_look_exchanged(twins)) {
      twins.evidence = 0;
      continue;
    }
    if (++twins.evidence < options_.twin_swap_groups) continue;
    twins.evidence = 0;
    std::swap(frame->markers[twins.a], frame->markers[twins.b]);
    if (distrusted_.size() < frame->markers.size())
      distrusted_.resize(frame->markers.size(), false);
    distrusted_[twins.a] = distrusted_[twins.b] = true;  // new segments, velocities kept
    ++exchanged;
  }
  return exchanged;
}

}  // namespace mocap
