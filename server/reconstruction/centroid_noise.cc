#include "server/reconstruction/centroid_noise.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace mocap {

double CentroidNoisePx(const Marker3D& marker) {
  const double n = static_cast<double>(marker.camera_slots.size());
  if (!marker.position_m || n < 2) return 0;
  return marker.rms_reprojection_px / std::sqrt((2 * n - 3) / (2 * n));
}

double TypicalCentroidNoisePx(const Frame3D& frame, double min_noise_px) {
  std::vector<double> noise;
  for (const Marker3D& m : frame.markers)
    if (m.position_m && m.camera_slots.size() >= 2) noise.push_back(CentroidNoisePx(m));
  if (noise.empty()) return min_noise_px;
  std::nth_element(noise.begin(), noise.begin() + noise.size() / 2, noise.end());
  return std::max(noise[noise.size() / 2], min_noise_px);
}

}  // namespace mocap
