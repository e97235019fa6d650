#include "server/export/backward_fill.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace mocap {
namespace {

bool Measured(const Eigen::Vector3d& p) { return std::isfinite(p.x()); }

// Both passes measured the marker in a group: at the same point, near, apart, or near or apart
// with the backward point seen by more cameras (BackwardFillOptions::outvote_views).
enum class Event { kNone, kJoin, kNear, kDisagree, kOutvoted };

// How many cameras measured marker m in group g (0: unknown).
int Views(const CameraMasks& masks, size_t g, size_t m) {
  if (g >= masks.size() || m >= masks[g].size()) return 0;
  return __builtin_popcountll(masks[g][m]);
}

Status CheckShapes(const PassRows& forward, const BackwardPassRows& backward) {
  const size_t groups = forward.size();
  if (backward.positions_m.size() != groups || backward.rms_px.size() != groups ||
      backward.segment.size() != groups) {
    return Error{"backward pass: " + std::to_string(backward.positions_m.size()) + " groups (" +
                 std::to_string(backward.rms_px.size()) + " with errors, " +
                 std::to_string(backward.segment.size()) + " with segments), the forward " +
                 std::to_string(groups)};
  }
  for (size_t g = 0; g < groups; ++g) {
    const size_t markers = forward[g].size();
    if (backward.positions_m[g].size() != markers || backward.rms_px[g].size() != markers ||
        backward.segment[g].size() != markers) {
      return Error{"backward pass: group " + std::to_string(g) + " has " +
                   std::to_string(backward.positions_m[g].size()) + " markers, the forward " +
                   std::to_string(markers)};
    }
  }
  return OkStatus();
}

// Whether backward's marker m in group g is clear of every other marker of the forward pass.
bool ClearOfOthers(const PassRows& forward, const Eigen::Vector3d& at, size_t g, size_t m,
                   double min_separation_m) {
  for (size_t n = 0; n < forward[g].size(); ++n) {
    if (n != m && Measured(forward[g][n]) && (forward[g][n] - at).norm() < min_separation_m)
      return false;
  }
  return true;
}

// The one marker of the forward pass within min_separation_m of `at` in group g, other than m,
// or -1 (none, or more than one).
int OnlyOtherNear(const PassRows& forward, const Eigen::Vector3d& at, size_t g, size_t m,
                  double min_separation_m) {
  int only = -1;
  for (size_t n = 0; n < forward[g].size(); ++n) {
    if (n == m || !Measured(forward[g][n]) || (forward[g][n] - at).norm() >= min_separation_m)
      continue;
    if (only >= 0) return -1;
    only = static_cast<int>(n);
  }
  return only;
}

// Whether the forward pass's marker disagreed with the backward one (`events`, its
// comparison) in the groups nearest g where the two were compared, and agreed in none of them.
bool DisputedNear(const std::vector<Event>& events, size_t g) {
  const size_t groups = events.size();
  for (size_t d = 1; d < groups; ++d) {
    bool agreed = false, disputed = false, compared = false;
    for (const size_t k : {g - d, g + d}) {  // g - d wraps past 0 to a huge index
      if (k >= groups || events[k] == Event::kNone) continue;
      compared = true;
      agreed = agreed || events[k] == Event::kJoin;
      disputed = disputed || events[k] == Event::kDisagree || events[k] == Event::kOutvoted;
    }
    if (compared) return disputed && !agreed;
    if (d > g && g + d >= groups) break;
  }
  return false;
}

// What an event says of the backward segment it is in: that it follows the marker, or not.
Event Said(Event e) { return e == Event::kOutvoted ? Event::kJoin : e; }

// The two passes compared, marker by marker.
struct Comparison {
  const CameraMasks& forward_cameras;
  const BackwardPassRows& backward;
  const BackwardFillOptions& options;
  double error_bound_px;

  // Whether backward's marker m in group g is a measurement that may be taken.
  bool Usable(size_t g, size_t m) const {
    return backward.segment[g][m] != 0 && Measured(backward.positions_m[g][m]) &&
           backward.rms_px[g][m] <= error_bound_px;
  }
  // Whether backward's marker m in group g, where the forward pass has n instead, outvotes
  // that forward point: seen by enough more cameras, with the backward pass's n not there.
  bool OutvotesOther(const PassRows& rows, size_t g, size_t m, size_t n) const {
    const Eigen::Vector3d& b_n = backward.positions_m[g][n];
    const bool n_there =
        Measured(b_n) && (b_n - backward.positions_m[g][m]).norm() < options.min_separation_m;
    return !n_there && Outvotes(g, m, Views(forward_cameras, g, n)) &&
           DisputedNear(Events(rows, n), g);
  }
  // Whether backward's marker m in group g was seen by enough more cameras than a forward
  // point seen by `forward_views` (0: unknown, never).
  bool Outvotes(size_t g, size_t m, int forward_views) const {
    return options.outvote_views > 0 && forward_views > 0 && Usable(g, m) &&
           Views(backward.camera_mask, g, m) >= forward_views + options.outvote_views;
  }
  // Per group: what comparing the passes there says of marker m's backward segment.
  std::vector<Event> Events(const PassRows& rows, size_t m) const {
    std::vector<Event> events(rows.size(), Event::kNone);
    for (size_t g = 0; g < rows.size(); ++g) {
      const Eigen::Vector3d& b = backward.positions_m[g][m];
      if (backward.segment[g][m] == 0 || !Measured(b) || !Measured(rows[g][m])) continue;
      const double apart_m = (rows[g][m] - b).norm();
      if (apart_m <= options.join_tolerance_m) {
        events[g] = Event::kJoin;
        continue;
      }
      const bool clear = ClearOfOthers(rows, b, g, m, options.min_separation_m);
      const bool elsewhere =
          apart_m > options.min_separation_m && (apart_m > options.far_apart_m || !clear);
      events[g] = clear && Outvotes(g, m, Views(forward_cameras, g, m)) ? Event::kOutvoted
                  : elsewhere                                           ? Event::kDisagree
                                                                        : Event::kNear;
    }
    return events;
  }
};

// Per group: whether marker m's backward segment there follows m: the nearest join or
// disagreement before it or after it, within the segment, is a join and neither is a
// disagreement (two near points say neither; an outvoted forward point, a join).
std::vector<bool> Followed(const std::vector<Event>& events, const BackwardPassRows& backward,
                           size_t m) {
  const size_t groups = events.size();
  std::vector<Event> before(groups, Event::kNone), after(groups, Event::kNone);
  std::map<uint32_t, Event> last;
  const auto says = [](Event e) { return e != Event::kNone && e != Event::kNear; };
  for (size_t g = 0; g < groups; ++g) {
    const uint32_t s = backward.segment[g][m];
    if (s == 0) continue;
    before[g] = last[s];
    if (says(events[g])) last[s] = Said(events[g]);
  }
  last.clear();
  for (size_t g = groups; g-- > 0;) {
    const uint32_t s = backward.segment[g][m];
    if (s == 0) continue;
    after[g] = last[s];
    if (says(events[g])) last[s] = Said(events[g]);
  }
  std::vector<bool> followed(groups, false);
  for (size_t g = 0; g < groups; ++g) {
    const bool joined = before[g] == Event::kJoin || after[g] == Event::kJoin;
    const bool disagreed = before[g] == Event::kDisagree || after[g] == Event::kDisagree;
    followed[g] = backward.segment[g][m] != 0 && joined && !disagreed;
  }
  return followed;
}

}  // namespace

double MedianErrorBoundPx(const PassRows& rows, const std::vector<std::vector<float>>& rms_px,
                          double ratio, double min_px) {
  std::vector<float> errors;
  for (size_t g = 0; g < rows.size() && g < rms_px.size(); ++g)
    for (size_t m = 0; m < rows[g].size() && m < rms_px[g].size(); ++m)
      if (Measured(rows[g][m]) && rms_px[g][m] > 0) errors.push_back(rms_px[g][m]);
  if (errors.empty()) return INFINITY;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return std::max(min_px, ratio * errors[errors.size() / 2]);
}

StatusOr<BackwardFillCounts> FillFromBackwardPass(PassRows* forward,
                                                  const CameraMasks& forward_cameras,
                                                  const BackwardPassRows& backward,
                                                  std::vector<std::vector<bool>>* changed,
                                                  const BackwardFillOptions& options) {
  if (Status shapes = CheckShapes(*forward, backward); !shapes.ok()) return Error{shapes.error()};
  const size_t groups = forward->size();
  const Comparison compare{forward_cameras, backward, options,
                           MedianErrorBoundPx(backward.positions_m, backward.rms_px,
                                              options.max_rms_ratio, options.min_rms_bound_px)};
  PassRows& rows = *forward;
  changed->assign(groups, {});
  for (size_t g = 0; g < groups; ++g) (*changed)[g].assign(rows[g].size(), false);
  BackwardFillCounts counts;
  const size_t markers = groups > 0 ? rows[0].size() : 0;
  for (size_t m = 0; m < markers; ++m) {
    const std::vector<Event> events = compare.Events(rows, m);  // column m as it was
    const std::vector<bool> followed = Followed(events, backward, m);
    for (size_t g = 0; g < groups; ++g) {
      const bool replaces = events[g] == Event::kOutvoted;
      if (!followed[g] || (Measured(rows[g][m]) && !replaces) || !compare.Usable(g, m)) continue;
      if (!ClearOfOthers(rows, backward.positions_m[g][m], g, m, options.min_separation_m)) {
        // Another marker's forward point on m's backward one, from fewer cameras: the forward
        // pass measured it on m's blobs.
        const int n =
            OnlyOtherNear(rows, backward.positions_m[g][m], g, m, options.min_separation_m);
        if (Measured(rows[g][m]) || n < 0 || !compare.OutvotesOther(rows, g, m, n)) continue;
        rows[g][n] = Eigen::Vector3d::Constant(NAN);
        (*changed)[g][n] = true;
        ++counts.taken_back;
      }
      ++(Measured(rows[g][m]) ? counts.replaced : counts.filled);
      rows[g][m] = backward.positions_m[g][m];
      (*changed)[g][m] = true;
    }
  }
  return counts;
}

}  // namespace mocap
