// A marker's thresholded blob: its disc (the marker's image, radius r px) and the anti-aliased
// edge the threshold lifts past it, edge_px wider all round, so the blob's area is
// pi (r + edge_px)^2 (MarkerLabellerOptions::blob_edge_px says why). Pure; no failure: a blob
// too small for its edge has disc radius <= 0.
#pragma once

#include <algorithm>
#include <cmath>

namespace mocap {

inline double DiscRadiusPx(double blob_area_px, double edge_px) {
  return std::sqrt(std::max(0.0, blob_area_px) / M_PI) - edge_px;
}

inline double BlobAreaOfDiscPx(double disc_radius_px, double edge_px) {
  const double radius_px = disc_radius_px + edge_px;
  return M_PI * radius_px * radius_px;
}

}  // namespace mocap
