#include "common/synth/synthetic_view.h"

#include <cmath>

namespace mocap {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t HashKey(uint64_t seed, uint64_t a, uint64_t b, uint64_t stream) {
  uint64_t h = SplitMix64(seed);
  h = SplitMix64(h ^ a);
  h = SplitMix64(h ^ b);
  return SplitMix64(h ^ stream);
}

enum Stream : uint64_t { kDropout = 1, kNoiseU1 = 2, kNoiseU2 = 3, kNoiseY1 = 4, kNoiseY2 = 5 };

}  // namespace

double HashUniform(uint64_t seed, uint64_t a, uint64_t b, uint64_t stream) {
  return static_cast<double>(HashKey(seed, a, b, stream) >> 11) * 0x1.0p-53;
}

double HashGaussian(uint64_t seed, uint64_t a, uint64_t b, uint64_t stream) {
  // Box-Muller from two independent uniforms (streams 2k and 2k+1).
  const double u1 = 1.0 - HashUniform(seed, a, b, 2 * stream);  // (0, 1]
  const double u2 = HashUniform(seed, a, b, 2 * stream + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::vector<SyntheticMarkerView> ObserveSyntheticFrame(
    const Camera& camera, const std::vector<Eigen::Vector3d>& markers_in_world_m, uint64_t frame,
    const SyntheticViewOptions& options) {
  std::vector<SyntheticMarkerView> views(markers_in_world_m.size());
  for (size_t m = 0; m < markers_in_world_m.size(); ++m) {
    SyntheticMarkerView& view = views[m];
    const Eigen::Vector3d& point = markers_in_world_m[m];
    if (!point.allFinite()) continue;
    const Eigen::Vector3d in_cam = camera.PointInCam(point);
    if (!(in_cam.z() > options.marker_diameter_m)) continue;
    const auto pixel = camera.ProjectToPixel(point);
    if (!pixel) continue;
    view.true_pixel = *pixel;
    view.radius_px = 0.5 * options.marker_diameter_m * camera.intrinsics.fx / in_cam.z();
    if (options.noise_px > 0) {
      view.drawn_pixel = *pixel + options.noise_px *
                                      Eigen::Vector2d(HashGaussian(options.seed, frame, m, kNoiseU1),
                                                      HashGaussian(options.seed, frame, m, kNoiseY1));
    } else {
      view.drawn_pixel = *pixel;
    }
    view.dropped = options.dropout > 0 && HashUniform(options.seed, frame, m, kDropout) < options.dropout;
    view.drawn = !view.dropped && camera.InImage(view.drawn_pixel);
  }
  return views;
}

MarkerTake TakeToWorldMetres(const MarkerTake& take) {
  MarkerTake out = take;
  const double scale = MetresPerUnit(take.units);
  for (auto& frame : out.positions) {
    for (Eigen::Vector3d& p : frame) {
      if (!p.allFinite()) continue;
      p *= scale;
      if (take.up_axis == UpAxis::kY) p = Eigen::Vector3d(p.x(), -p.z(), p.y());
    }
  }
  out.units = LengthUnit::kMetre;
  out.up_axis = UpAxis::kZ;
  return out;
}

}  // namespace mocap
