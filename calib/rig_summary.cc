#include "calib/rig_summary.h"

#include <algorithm>
#include <cstdio>

namespace mocap::calib {
namespace {

Eigen::Vector3d CenterInMetres(const Camera& camera) {
  return camera.InUnits(LengthUnit::kMetre).CenterInWorld();
}

std::string Format(const char* format, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), format, a, b, c);
  return buf;
}

}  // namespace

std::vector<Baseline> Baselines(const std::vector<NamedCamera>& cameras) {
  std::vector<Baseline> out;
  for (size_t i = 0; i < cameras.size(); ++i)
    for (size_t j = i + 1; j < cameras.size(); ++j)
      out.push_back(
          {cameras[i].name, cameras[j].name,
           (CenterInMetres(cameras[i].camera) - CenterInMetres(cameras[j].camera)).norm()});
  return out;
}

std::string RigSummaryText(const std::vector<NamedCamera>& cameras) {
  std::string out;
  for (const NamedCamera& nc : cameras) {
    const Camera& c = nc.camera;
    const Eigen::Vector3d p = CenterInMetres(c);
    out += nc.name + "  " + std::to_string(c.image_width) + "x" + std::to_string(c.image_height) +
           Format("  fx %.1f fy %.1f", c.intrinsics.fx, c.intrinsics.fy) +
           Format("  c (%.1f, %.1f)", c.intrinsics.cx, c.intrinsics.cy) +
           Format("  k1 %.3f", c.distortion.k1) +
           Format("  centre (%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
    if (c.rms_px) out += Format("  rms %.3f px", *c.rms_px);
    out += "\n";
  }
  const auto baselines = Baselines(cameras);
  if (!baselines.empty()) {
    auto [lo, hi] = std::minmax_element(
        baselines.begin(), baselines.end(),
        [](const Baseline& x, const Baseline& y) { return x.distance_m < y.distance_m; });
    out += "baselines: " + std::to_string(baselines.size()) + " pairs" +
           Format(", shortest %.3f m", lo->distance_m) + " (" + lo->a + "-" + lo->b + ")" +
           Format(", longest %.3f m", hi->distance_m) + " (" + hi->a + "-" + hi->b + ")\n";
  }
  return out;
}

nlohmann::json IntrinsicsJson(const Camera& c) {
  return {{"image_width", c.image_width},
          {"image_height", c.image_height},
          {"fx_px", c.intrinsics.fx},
          {"fy_px", c.intrinsics.fy},
          {"cx_px", c.intrinsics.cx},
          {"cy_px", c.intrinsics.cy},
          {"distortion",
           {c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2, c.distortion.k3}}};
}

nlohmann::json CameraJson(const NamedCamera& nc) {
  const Camera& c = nc.camera;
  const Eigen::Vector3d p = CenterInMetres(c);
  nlohmann::json j = IntrinsicsJson(c);
  j["name"] = nc.name;
  j["center_in_world_m"] = {p.x(), p.y(), p.z()};
  if (c.rms_px) j["rms_px"] = *c.rms_px;
  return j;
}

nlohmann::json RigSummaryJson(const std::vector<NamedCamera>& cameras) {
  nlohmann::json j;
  j["cameras"] = nlohmann::json::array();
  for (const NamedCamera& nc : cameras) j["cameras"].push_back(CameraJson(nc));
  j["baselines"] = nlohmann::json::array();
  for (const Baseline& b : Baselines(cameras))
    j["baselines"].push_back({{"a", b.a}, {"b", b.b}, {"distance_m", b.distance_m}});
  return j;
}

}  // namespace mocap::calib
