// MarkerLabeller::CentresInMergedBlobs (see marker_labeller.h). Units: pixels (distorted),
// metres; the sizes are disc areas in m^2 at 1 m depth and unit focal length (Track::usual_size).
#include <algorithm>
#include <cmath>

#include "server/reconstruction/marker_labeller.h"

namespace mocap {

std::vector<Eigen::Vector2d> MarkerLabeller::CentresInMergedBlobs(
    const ViewLabels& view, int m,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions) const {
  const Camera& camera = *view.camera;
  const double focal_px = camera.intrinsics.fx;
  struct Live {
    Eigen::Vector2d pixel;
    double weight_px;     // its disc's expected area (its share of the centroid); 0: no size known
    double blob_area_px;  // the expected area of its blob alone
    double depth_m;
  };
  std::vector<Live> live;
  for (size_t n = 0; n < live_positions.size(); ++n) {
    if (!live_positions[n] || static_cast<int>(n) == m) continue;
    const auto pixel = camera.ProjectToPixel(*live_positions[n]);
    const double depth_m = camera.PointInCam(*live_positions[n]).z();
    if (!pixel || !(depth_m > 0)) continue;
    const float size = ExpectedSize(n);
    live.push_back({*pixel, size * std::pow(focal_px / depth_m, 2),
                    ExpectedBlobAreaPx(size, depth_m, focal_px), depth_m});
  }
  std::vector<Eigen::Vector2d> out;
  const auto& points = view.view->frame.points;
  for (size_t p = 0; p < points.size(); ++p) {
    if (!view.point_taken[p] || view.label[p] != protocol::kUnlabeled) continue;
    const Eigen::Vector2d centroid(points[p].x, points[p].y);
    const double reach_px =
        std::sqrt(std::max(0.0f, points[p].area_px) / M_PI) + options_.merge_margin_px;
    Eigen::Vector2d weighted_sum = Eigen::Vector2d::Zero(), sum = Eigen::Vector2d::Zero();
    double weights = 0, blob_areas_px = 0, largest_px = 0, depth_sum_m = 0;
    int members = 0;
    bool sized = usual_size_ > 0;
    for (const Live& l : live) {
      if ((l.pixel - centroid).norm() > reach_px) continue;
      ++members;
      sized = sized && l.weight_px > 0;
      weighted_sum += l.weight_px * l.pixel;
      sum += l.pixel;
      weights += l.weight_px;
      blob_areas_px += l.blob_area_px;
      largest_px = std::max(largest_px, l.blob_area_px);
      depth_sum_m += l.depth_m;
    }
    if (members == 0) continue;
    if (!sized) {  // every member weighs the same
      out.push_back(centroid * (members + 1) - sum);
      continue;
    }
    // m's expected area: every marker's usual size, at its partners' depth.
    const double own_px = usual_size_ * std::pow(focal_px * members / depth_sum_m, 2);
    if (points[p].area_px < options_.merged_min_area_ratio * largest_px) continue;
    if (points[p].area_px > options_.merge_area_ratio * (blob_areas_px + BlobAreaPx(own_px)))
      continue;
    out.push_back((centroid * (weights + own_px) - weighted_sum) / own_px);
  }
  return out;
}

int MarkerLabeller::MergedConfirmations(
    const std::vector<ViewLabels>& views, int m, const Eigen::Vector3d& x_m,
    const std::vector<std::pair<size_t, int>>& clean, size_t skip,
    const std::vector<std::optional<Eigen::Vector3d>>& live_positions,
    MergedCentres* centres) const {
  if (!options_.merged_support) return 0;
  centres->resize(views.size());
  int confirmations = 0;
  for (size_t w = 0; w < views.size(); ++w) {
    const auto in_clean = [&](const std::pair<size_t, int>& vp) { return vp.first == w; };
    if (w == skip || std::any_of(clean.begin(), clean.end(), in_clean)) continue;
    const auto projected = views[w].camera->ProjectToPixel(x_m);
    if (!projected) continue;
    auto& in_merged = (*centres)[w];
    if (!in_merged) in_merged = CentresInMergedBlobs(views[w], m, live_positions);
    confirmations += std::any_of(in_merged->begin(), in_merged->end(), [&](const auto& c) {
      return (c - *projected).norm() <= options_.merged_support_inlier_px;
    });
  }
  return confirmations;
}

}  // namespace mocap
