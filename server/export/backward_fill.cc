#include "server/export/backward_fill.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace mocap {
namespace {

bool Measured(const Eigen::Vector3d& p) { return std::isfinite(p.x()); }

// Whether backward's marker m in group g is clear of every other marker of the forward pass.
bool ClearOfOthers(const PassRows& forward, const PassRows& backward, size_t g, size_t m,
                   double min_separation_m) {
  for (size_t n = 0; n < forward[g].size(); ++n) {
    if (n != m && Measured(forward[g][n]) &&
        (forward[g][n] - backward[g][m]).norm() < min_separation_m)
      return false;
  }
  return true;
}

// The backward rows without the measurements whose error is too large.
PassRows Clean(const PassRows& backward, const PassErrors& rms_px,
               const BackwardFillOptions& options) {
  std::vector<float> errors;
  for (size_t g = 0; g < backward.size(); ++g)
    for (size_t m = 0; m < backward[g].size(); ++m)
      if (Measured(backward[g][m]) && rms_px[g][m] > 0) errors.push_back(rms_px[g][m]);
  if (errors.empty()) return backward;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  const double bound =
      std::max(options.min_rms_bound_px, options.max_rms_ratio * errors[errors.size() / 2]);
  PassRows clean = backward;
  for (size_t g = 0; g < clean.size(); ++g)
    for (size_t m = 0; m < clean[g].size(); ++m)
      if (rms_px[g][m] > bound) clean[g][m] = Eigen::Vector3d::Constant(NAN);
  return clean;
}

}  // namespace

StatusOr<int> FillFromBackwardPass(PassRows* forward, const PassRows& backward_measured,
                                   const PassErrors& backward_rms_px,
                                   std::vector<std::vector<bool>>* taken,
                                   const BackwardFillOptions& options) {
  if (forward->size() != backward_measured.size() ||
      backward_rms_px.size() != backward_measured.size()) {
    return Error{"backward pass: " + std::to_string(backward_measured.size()) + " groups (" +
                 std::to_string(backward_rms_px.size()) + " with errors), the forward " +
                 std::to_string(forward->size())};
  }
  const size_t groups = forward->size();
  for (size_t g = 0; g < groups; ++g) {
    if ((*forward)[g].size() != backward_measured[g].size() ||
        backward_rms_px[g].size() != backward_measured[g].size()) {
      return Error{"backward pass: group " + std::to_string(g) + " has " +
                   std::to_string(backward_measured[g].size()) + " markers (" +
                   std::to_string(backward_rms_px[g].size()) + " errors), the forward " +
                   std::to_string((*forward)[g].size())};
    }
  }
  const PassRows backward = Clean(backward_measured, backward_rms_px, options);
  const PassRows original = *forward;
  taken->assign(groups, {});
  for (size_t g = 0; g < groups; ++g) (*taken)[g].assign(original[g].size(), false);
  int count = 0;
  const size_t markers = groups > 0 ? original[0].size() : 0;
  for (size_t m = 0; m < markers; ++m) {
    size_t g = 0;
    while (g < groups) {
      if (Measured(original[g][m]) || !Measured(backward[g][m])) {
        ++g;
        continue;
      }
      const size_t first = g;
      while (g < groups && !Measured(original[g][m]) && Measured(backward[g][m])) ++g;
      const size_t after = g;  // the group the backward track came from
      const bool joins = after < groups && Measured(original[after][m]) &&
                         Measured(backward[after][m]) &&
                         (original[after][m] - backward[after][m]).norm() <=
                             options.join_tolerance_m;
      const bool disagrees_before = first > 0 && Measured(original[first - 1][m]) &&
                                    Measured(backward[first - 1][m]) &&
                                    (original[first - 1][m] - backward[first - 1][m]).norm() >
                                        options.join_tolerance_m;
      if (!joins || disagrees_before) continue;
      bool clear = true;
      for (size_t r = first; r < after && clear; ++r)
        clear = ClearOfOthers(original, backward, r, m, options.min_separation_m);
      if (!clear) continue;
      for (size_t r = first; r < after; ++r) {
        (*forward)[r][m] = backward[r][m];
        (*taken)[r][m] = true;
        ++count;
      }
    }
  }
  return count;
}

}  // namespace mocap
