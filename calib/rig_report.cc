#include "calib/rig_report.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "calib/extrinsic.h"
#include "calib/report.h"
#include "calib/rig_summary.h"

namespace mocap::calib {
namespace {

std::vector<NamedCamera> CamerasOf(const RigResult& r) {
  std::vector<NamedCamera> out;
  for (const RigCameraResult& c : r.cameras) out.push_back(c.camera);
  return out;
}

// Camera i relative to camera 0: rotation angle (deg) and centre in camera 0's frame (m).
void Relative(const Camera& ci, const Camera& c0, double* angle_deg, Eigen::Vector3d* centre) {
  const Eigen::Matrix3d r = ci.rotation_cam_from_world * c0.rotation_cam_from_world.transpose();
  *angle_deg = Eigen::AngleAxisd(r).angle() * 180.0 / 3.14159265358979323846;
  *centre = c0.rotation_cam_from_world * (ci.CenterInWorld() - c0.CenterInWorld());
}

}  // namespace

std::string RigResultText(const RigResult& r) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "rig of %zu cameras; reprojection RMS %.3f px (all corners)\n",
                r.cameras.size(), r.rms_px);
  out += buf;
  const Camera& c0 = r.cameras[0].camera.camera;
  for (const RigCameraResult& c : r.cameras) {
    double angle = 0;
    Eigen::Vector3d centre;
    Relative(c.camera.camera, c0, &angle, &centre);
    std::snprintf(buf, sizeof(buf),
                  "%s  rms %.3f px (alone %.3f)  fx %.1f fy %.1f  relative to %s: rotation %.2f "
                  "deg, centre (%.3f, %.3f, %.3f) m\n",
                  c.camera.name.c_str(), c.rms_px, c.initial_rms_px,
                  c.camera.camera.intrinsics.fx, c.camera.camera.intrinsics.fy,
                  r.cameras[0].camera.name.c_str(), angle, centre.x(), centre.y(), centre.z());
    out += buf;
  }
  for (const Baseline& b : Baselines(CamerasOf(r))) {
    std::snprintf(buf, sizeof(buf), "baseline %s-%s %.4f m\n", b.a.c_str(), b.b.c_str(), b.distance_m);
    out += buf;
  }
  std::snprintf(buf, sizeof(buf),
                "triangulated board corners vs the known board: RMS %.3f mm, max %.3f mm "
                "(%d corners, %d moments seen by 2+ cameras)\n",
                r.accuracy.rms_mm, r.accuracy.max_mm, r.accuracy.points, r.accuracy.moments);
  out += buf;
  return out;
}

nlohmann::json RigResultJson(const RigResult& r) {
  nlohmann::json j = RigSummaryJson(CamerasOf(r));
  j["rms_px"] = r.rms_px;
  const Camera& c0 = r.cameras[0].camera.camera;
  for (size_t i = 0; i < r.cameras.size(); ++i) {
    double angle = 0;
    Eigen::Vector3d centre;
    Relative(r.cameras[i].camera.camera, c0, &angle, &centre);
    nlohmann::json& cj = j["cameras"][i];
    cj["rms_px"] = r.cameras[i].rms_px;
    cj["initial_rms_px"] = r.cameras[i].initial_rms_px;
    cj["rotation_from_first_deg"] = angle;
    cj["center_in_first_camera_m"] = {centre.x(), centre.y(), centre.z()};
    nlohmann::json views = nlohmann::json::array();
    for (double v : r.cameras[i].view_rms_px) views.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json());
    cj["view_rms_px"] = views;
  }
  j["accuracy"] = {{"rms_mm", r.accuracy.rms_mm}, {"max_mm", r.accuracy.max_mm},
                   {"points", r.accuracy.points}, {"moments", r.accuracy.moments}};
  j["world_moment"] = r.world_moment;
  return j;
}

Status WriteRigReportPng(const std::string& path, const RigResult& r, const BoardSpec& board,
                         const std::string& worst_image_file) {
  ErrorBars bars;
  char buf[200];
  std::snprintf(buf, sizeof(buf), "reprojection RMS per view and camera (all: %.3f px)", r.rms_px);
  bars.title = buf;
  for (const RigCameraResult& c : r.cameras) {
    for (size_t m = 0; m < c.view_rms_px.size(); ++m) {
      if (!std::isfinite(c.view_rms_px[m])) continue;
      bars.labels.push_back(c.camera.name + " #" + std::to_string(m));
      bars.rms_px.push_back(c.view_rms_px[m]);
    }
  }
  const int width = std::max(640, static_cast<int>(bars.rms_px.size()) * 14 + 60);
  WorstView view;
  const RigCameraResult& worst = r.cameras[r.worst_camera];
  std::snprintf(buf, sizeof(buf), "worst view: %s moment %d, %.3f px", worst.camera.name.c_str(),
                r.worst_moment, worst.view_rms_px[r.worst_moment]);
  view.title = buf;
  std::error_code ec;
  if (std::filesystem::is_regular_file(worst_image_file, ec)) view.image = cv::imread(worst_image_file);
  view.image_size = cv::Size(worst.camera.camera.image_width, worst.camera.camera.image_height);
  view.detected_px = r.worst_detected_px;
  view.reprojected_px = r.worst_reprojected_px;
  std::vector<cv::Point3d> corners;
  for (const auto& pose : r.world_from_board) {
    if (!pose) continue;
    for (const cv::Point3f& p : BoardObjectPoints(board)) {
      const Eigen::Vector3d w = *pose * Eigen::Vector3d(p.x, p.y, p.z);
      corners.emplace_back(w.x(), w.y(), w.z());
    }
  }
  return WritePanelsPng(path, {DrawErrorBars(bars, width), DrawWorstView(view, 640),
                               DrawRigTopView(CamerasOf(r), corners, 640)});
}

}  // namespace mocap::calib
