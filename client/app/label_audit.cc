#include "client/app/label_audit.h"

#include <cstdio>
#include <limits>

namespace mocap {

LabelAudit::LabelAudit(const std::vector<std::string>& truth_names, double max_offset_px)
    : max_offset_px_(max_offset_px) {
  for (size_t t = 0; t < truth_names.size(); ++t)
    truth_index_.emplace(truth_names[t], static_cast<int>(t));
}

void LabelAudit::Add(const std::vector<TrackedMarker>& markers,
                     const std::vector<std::optional<Eigen::Vector2d>>& true_pixels) {
  for (const TrackedMarker& m : markers) {
    if (m.state != TrackState::kTracked) continue;
    const auto found = truth_index_.find(m.name);
    if (found == truth_index_.end()) continue;
    const int own = found->second;
    if (!m.identity_sure) {
      ++counts_.unsure;
      continue;
    }
    ++counts_.sure;
    constexpr double kNone = std::numeric_limits<double>::infinity();
    const auto distance = [&](size_t t) {
      return t < true_pixels.size() && true_pixels[t] ? (m.position_px - *true_pixels[t]).norm()
                                                      : kNone;
    };
    const double own_px = distance(static_cast<size_t>(own));
    if (own_px <= max_offset_px_) continue;
    for (size_t t = 0; t < true_pixels.size(); ++t) {
      if (static_cast<int>(t) != own && distance(t) < own_px) {
        ++counts_.sure_wrong;
        break;
      }
    }
  }
}

std::string LabelAudit::Summary() const {
  const double percent =
      counts_.sure > 0 ? 100.0 * static_cast<double>(counts_.sure_wrong) / counts_.sure : 0;
  char text[160];
  std::snprintf(text, sizeof(text),
                "%llu sure labels, %llu on another marker's blob (%.2f%%), %llu tracked unsure",
                static_cast<unsigned long long>(counts_.sure),
                static_cast<unsigned long long>(counts_.sure_wrong), percent,
                static_cast<unsigned long long>(counts_.unsure));
  return text;
}

}  // namespace mocap
