#include "server/export/gap_bridge.h"

#include <algorithm>
#include <cmath>

#include "common/geometry/robust_triangulation.h"
#include "server/reconstruction/blob_size.h"

namespace mocap {
namespace {

bool Measured(const Eigen::Vector3d& p) { return std::isfinite(p.x()); }

// The velocity (metres per group) at measurement `at`, from its neighbour `other` one group
// away (before or after), or the chord's when that neighbour is missing.
Eigen::Vector3d VelocityAt(const PassRows& rows, size_t m, size_t at, long other,
                           const Eigen::Vector3d& chord_velocity) {
  if (other < 0 || static_cast<size_t>(other) >= rows.size() || !Measured(rows[other][m]))
    return chord_velocity;
  return other < static_cast<long>(at) ? Eigen::Vector3d(rows[at][m] - rows[other][m])
                                       : Eigen::Vector3d(rows[other][m] - rows[at][m]);
}

// The gap's samples between measurements at `before` and `after` (cubic Hermite in groups).
void AddGapPath(const PassRows& rows, size_t m, size_t before, size_t after,
                std::vector<GapSample>* out) {
  const Eigen::Vector3d& p0 = rows[before][m];
  const Eigen::Vector3d& p1 = rows[after][m];
  const double span = static_cast<double>(after - before);
  const Eigen::Vector3d chord = (p1 - p0) / span;
  const Eigen::Vector3d v0 = VelocityAt(rows, m, before, static_cast<long>(before) - 1, chord);
  const Eigen::Vector3d v1 = VelocityAt(rows, m, after, static_cast<long>(after) + 1, chord);
  for (size_t g = before + 1; g < after; ++g) {
    const double s = static_cast<double>(g - before) / span;
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    out->push_back({g, m, h00 * p0 + h10 * span * v0 + h01 * p1 + h11 * span * v1});
  }
}

// The offset from the path above which a bridge is not taken: offset_ratio times the median
// distance, over the take, between a measurement and the path a 1-group gap there would have.
double OffsetBound(const PassRows& rows, const GapBridgeOptions& options) {
  std::vector<double> offsets;
  std::vector<GapSample> one;
  for (size_t g = 1; g + 1 < rows.size(); ++g) {
    for (size_t m = 0; m < rows[g].size(); ++m) {
      if (!Measured(rows[g][m]) || !Measured(rows[g - 1][m]) || !Measured(rows[g + 1][m])) continue;
      one.clear();
      AddGapPath(rows, m, g - 1, g + 1, &one);
      offsets.push_back((one.front().path_m - rows[g][m]).norm());
    }
  }
  if (offsets.empty()) return options.min_offset_m;
  std::nth_element(offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
  return std::clamp(options.offset_ratio * offsets[offsets.size() / 2], options.min_offset_m,
                    options.max_offset_m);
}

// Another marker of the group: where it is, and the cameras that measured it there (0: unknown).
struct Other {
  Eigen::Vector3d at_m;
  uint64_t camera_mask = 0;
  bool SeenBy(int slot) const {
    return camera_mask == 0 || slot < 0 || slot >= 64 || (camera_mask >> slot & 1) != 0;
  }
};

// The other markers of a group where they are: measured, or on a gap's path (`group_gaps`: the
// gaps' samples in that group).
std::vector<Other> OthersAt(const PassRows& rows, const CameraMasks& camera_masks,
                            const std::vector<GapSample>& group_gaps, const GapSample& sample) {
  const size_t g = sample.group;
  std::vector<Other> others;
  for (size_t n = 0; n < rows[g].size(); ++n) {
    if (n == sample.marker || !Measured(rows[g][n])) continue;
    const bool known = g < camera_masks.size() && n < camera_masks[g].size();
    others.push_back({rows[g][n], known ? camera_masks[g][n] : 0});
  }
  for (const GapSample& gap : group_gaps)
    if (gap.marker != sample.marker) others.push_back({gap.path_m, 0});
  return others;
}

// R f (pixel metres) of the markers in `view`: its lone blobs' radius times their depth
// (GapBridgeOptions::blob_edge_px), the median over the markers measured by it on a point of
// their own; NaN when none is.
double LoneRadiusFocal(const BridgeView& view, const std::vector<Eigen::Vector3d>& measured,
                       const std::vector<uint64_t>& masks, const GapBridgeOptions& options) {
  constexpr double kAlonePx = 3.0;
  if (view.slot < 0 || view.slot >= 64 || view.area_px.size() != view.points_px.size()) return NAN;
  std::vector<Eigen::Vector2d> at_px(measured.size(), Eigen::Vector2d::Constant(NAN));
  for (size_t n = 0; n < measured.size(); ++n) {
    if (!Measured(measured[n])) continue;
    if (auto p = view.camera->ProjectToPixel(measured[n])) at_px[n] = *p;
  }
  std::vector<double> estimates;
  for (size_t n = 0; n < measured.size(); ++n) {
    if (n >= masks.size() || (masks[n] >> view.slot & 1) == 0 || !std::isfinite(at_px[n].x()))
      continue;
    bool alone = true;
    for (size_t o = 0; o < measured.size() && alone; ++o)
      alone = o == n || !std::isfinite(at_px[o].x()) || (at_px[o] - at_px[n]).norm() > kAlonePx;
    if (!alone) continue;
    for (size_t i = 0; i < view.points_px.size(); ++i) {
      if ((view.points_px[i] - at_px[n]).norm() > options.own_point_px || view.area_px[i] <= 0)
        continue;
      const double r_px = DiscRadiusPx(view.area_px[i], options.blob_edge_px);
      if (r_px > 0) estimates.push_back(r_px * view.camera->PointInCam(measured[n]).z());
      break;
    }
  }
  if (estimates.empty()) return NAN;
  std::nth_element(estimates.begin(), estimates.begin() + estimates.size() / 2, estimates.end());
  return estimates[estimates.size() / 2];
}

// Whether point i of `view` is larger than a lone marker's blob at the path's depth.
bool MergedSized(const BridgeView& view, size_t i, double lone_radius_focal,
                 const Eigen::Vector3d& path_m, const GapBridgeOptions& options) {
  const double depth = view.camera->PointInCam(path_m).z();
  if (!std::isfinite(lone_radius_focal) || depth <= 0 || i >= view.area_px.size()) return true;
  return view.area_px[i] > options.lone_area_ratio *
                               BlobAreaOfDiscPx(lone_radius_focal / depth, options.blob_edge_px);
}

// The point of `view` that is the marker's: nearest the path's projection, within the radius,
// with every other marker projecting at least twice as far from it plus the clearance, or within
// shared_px of the path's projection (`shared` is then set: the point may be the other's). A
// marker this camera did not measure takes the point only when it is nearer than the path, or
// the blob is merged-sized (`lone_radius_focal`: LoneRadiusFocal).
std::optional<Eigen::Vector2d> MarkersPoint(const BridgeView& view, const Eigen::Vector3d& path_m,
                                            const std::vector<Other>& others,
                                            double lone_radius_focal, double radius_px,
                                            const GapBridgeOptions& options, bool* shared) {
  *shared = false;
  const auto at = view.camera->ProjectToPixel(path_m);
  if (!at || !view.camera->InImage(*at)) return std::nullopt;
  std::optional<size_t> nearest;
  double nearest_px = radius_px;
  for (size_t i = 0; i < view.points_px.size(); ++i) {
    const double d = (view.points_px[i] - *at).norm();
    if (d <= nearest_px) nearest_px = d, nearest = i;
  }
  if (!nearest) return std::nullopt;
  const Eigen::Vector2d& point = view.points_px[*nearest];
  for (const Other& other : others) {
    const auto other_at = view.camera->ProjectToPixel(other.at_m);
    if (!other_at) continue;
    const double from_other_px = (point - *other_at).norm();
    if (from_other_px >= 2 * nearest_px + options.clearance_px) continue;
    if (!other.SeenBy(view.slot)) {
      if (from_other_px < nearest_px ||
          MergedSized(view, *nearest, lone_radius_focal, path_m, options))
        return std::nullopt;
      continue;
    }
    if ((*other_at - *at).norm() > options.shared_px) return std::nullopt;
    *shared = true;
  }
  return point;
}

struct Bounds {
  double rms_px = 0;
  double offset_m = 0;
};

// How far from the path's projection the marker's point can be: the offset bound seen from the
// camera (metres: the journal's cameras) plus the reprojection error bound, at most
// search_radius_px.
double SearchRadiusPx(const Camera& camera, const GapSample& sample, const Bounds& bounds,
                      const GapBridgeOptions& options) {
  const double depth = camera.PointInCam(sample.path_m).z();
  if (depth <= 0) return 0;
  const double px_per_m = std::max(camera.intrinsics.fx, camera.intrinsics.fy) / depth;
  return std::min(options.search_radius_px, bounds.offset_m * px_per_m + bounds.rms_px);
}

// `lone_radius_focal`: per view, LoneRadiusFocal.
std::optional<Eigen::Vector3d> Bridge(const std::vector<BridgeView>& views,
                                      const std::vector<double>& lone_radius_focal,
                                      const GapSample& sample, const std::vector<Other>& others,
                                      const Bounds& bounds, const GapBridgeOptions& options) {
  std::vector<Observation> observations;
  int own = 0;  // views whose point is nobody else's
  for (size_t v = 0; v < views.size(); ++v) {
    const BridgeView& view = views[v];
    if (view.camera == nullptr) continue;
    bool shared = false;
    if (auto p =
            MarkersPoint(view, sample.path_m, others, lone_radius_focal[v],
                         SearchRadiusPx(*view.camera, sample, bounds, options), options, &shared)) {
      observations.push_back({view.camera, *p});
      own += shared ? 0 : 1;
    }
  }
  if (own < 2) return std::nullopt;
  RobustTriangulationOptions triangulation;
  triangulation.inlier_threshold_px = 1.0;  // the server's (group_triangulation.cc)
  const auto point = TriangulateRobust(observations, triangulation);
  if (!point || point->inliers.size() < 2) return std::nullopt;
  const Eigen::Vector3d& at = point->point.point_in_world;
  if ((at - sample.path_m).norm() > bounds.offset_m) return std::nullopt;
  if (point->point.rms_reprojection_error_px > bounds.rms_px) return std::nullopt;
  for (const Other& other : others)
    if ((other.at_m - at).norm() < options.min_separation_m) return std::nullopt;
  return at;
}

}  // namespace

std::vector<GapSample> FindShortGaps(const PassRows& rows, int max_gap) {
  std::vector<GapSample> gaps;
  const size_t markers = rows.empty() ? 0 : rows.front().size();
  for (size_t m = 0; m < markers; ++m) {
    long last = -1;  // the last group that measured m
    for (size_t g = 0; g < rows.size(); ++g) {
      if (m >= rows[g].size() || !Measured(rows[g][m])) continue;
      const long missing = static_cast<long>(g) - last - 1;
      if (last >= 0 && missing > 0 && missing <= max_gap)
        AddGapPath(rows, m, static_cast<size_t>(last), g, &gaps);
      last = static_cast<long>(g);
    }
  }
  std::sort(gaps.begin(), gaps.end(), [](const GapSample& a, const GapSample& b) {
    return a.group != b.group ? a.group < b.group : a.marker < b.marker;
  });
  return gaps;
}

StatusOr<int> BridgeShortGaps(PassRows* rows, const std::vector<std::vector<float>>& rms_px,
                              const CameraMasks& camera_masks, const GroupViewsFn& views_of,
                              std::vector<std::vector<bool>>* bridged,
                              const GapBridgeOptions& options) {
  const std::vector<GapSample> gaps = FindShortGaps(*rows, options.max_gap);
  const Bounds bounds{
      MedianErrorBoundPx(*rows, rms_px, options.max_rms_ratio, options.min_rms_bound_px),
      OffsetBound(*rows, options)};
  std::vector<std::pair<GapSample, Eigen::Vector3d>> taken;
  for (size_t first = 0, end = 0; first < gaps.size(); first = end) {
    end = first;
    while (end < gaps.size() && gaps[end].group == gaps[first].group) ++end;
    const std::vector<GapSample> group_gaps(gaps.begin() + first, gaps.begin() + end);
    const size_t g = gaps[first].group;
    auto views = views_of(g);
    if (!views.ok()) return Error{views.error()};
    std::vector<double> lone_radius_focal;
    for (const BridgeView& view : *views) {
      lone_radius_focal.push_back(
          view.camera == nullptr || g >= camera_masks.size()
              ? NAN
              : LoneRadiusFocal(view, (*rows)[g], camera_masks[g], options));
    }
    for (const GapSample& sample : group_gaps) {
      if (auto at = Bridge(*views, lone_radius_focal, sample,
                           OthersAt(*rows, camera_masks, group_gaps, sample), bounds, options))
        taken.emplace_back(sample, *at);
    }
  }
  bridged->assign(rows->size(), {});
  for (size_t g = 0; g < rows->size(); ++g) (*bridged)[g].assign((*rows)[g].size(), false);
  for (const auto& [sample, at] : taken) {
    (*rows)[sample.group][sample.marker] = at;
    (*bridged)[sample.group][sample.marker] = true;
  }
  return static_cast<int>(taken.size());
}

}  // namespace mocap
