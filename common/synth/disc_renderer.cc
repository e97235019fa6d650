#include "common/synth/disc_renderer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/util/check.h"

namespace mocap {

void RenderDisc(cv::Mat* image, const Eigen::Vector2d& centre_px, double radius_px,
                int supersample) {
  MOCAP_CHECK(image != nullptr && image->type() == CV_8UC1);
  if (!(radius_px > 0) || !std::isfinite(radius_px) || !centre_px.allFinite()) return;
  const int n = std::clamp(supersample, 1, 64);
  // Bounding box of pixels whose area can intersect the disc, clipped to the image.
  const int col_min = std::max(0, static_cast<int>(std::floor(centre_px.x() - radius_px + 0.5)));
  const int row_min = std::max(0, static_cast<int>(std::floor(centre_px.y() - radius_px + 0.5)));
  const int col_max =
      std::min(image->cols - 1, static_cast<int>(std::ceil(centre_px.x() + radius_px - 0.5)));
  const int row_max =
      std::min(image->rows - 1, static_cast<int>(std::ceil(centre_px.y() + radius_px - 0.5)));
  if (col_min > col_max || row_min > row_max) return;

  const double r2 = radius_px * radius_px;
  const double step = 1.0 / n;
  const double samples = static_cast<double>(n) * n;
  // Sub-sample offsets from the pixel centre: -0.5 + (i + 0.5) / n.
  std::vector<double> offsets(n);
  for (int i = 0; i < n; ++i) offsets[i] = -0.5 + (i + 0.5) * step;

  for (int row = row_min; row <= row_max; ++row) {
    uchar* line = image->ptr<uchar>(row);
    for (int col = col_min; col <= col_max; ++col) {
      int inside = 0;
      for (int sy = 0; sy < n; ++sy) {
        const double dy = row + offsets[sy] - centre_px.y();
        const double rest = r2 - dy * dy;
        if (rest < 0) continue;
        for (int sx = 0; sx < n; ++sx) {
          const double dx = col + offsets[sx] - centre_px.x();
          if (dx * dx <= rest) ++inside;
        }
      }
      if (inside == 0) continue;
      const int add = static_cast<int>(std::lround(255.0 * inside / samples));
      line[col] = static_cast<uchar>(std::min(255, line[col] + add));
    }
  }
}

}  // namespace mocap
