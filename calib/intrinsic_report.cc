#include "calib/intrinsic_report.h"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "calib/report.h"
#include "calib/rig_summary.h"

namespace mocap::calib {
namespace {

std::string BaseName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

}  // namespace

size_t WorstViewIndex(const IntrinsicResult& result) {
  size_t worst = 0;
  for (size_t i = 1; i < result.views.size(); ++i)
    if (result.views[i].rms_px > result.views[worst].rms_px) worst = i;
  return worst;
}

std::string IntrinsicSummaryText(const IntrinsicResult& r, size_t images,
                                 const std::vector<std::string>& skipped) {
  const Camera& c = r.camera;
  char buf[512];
  std::string out;
  std::snprintf(buf, sizeof(buf),
                "%zu of %zu images used; reprojection RMS %.3f px\n"
                "fx %.2f  fy %.2f  cx %.2f  cy %.2f (px)\n"
                "distortion k1 %.4f  k2 %.4f  p1 %.5f  p2 %.5f  k3 %.4f\n",
                r.views.size(), images, r.rms_px, c.intrinsics.fx, c.intrinsics.fy, c.intrinsics.cx,
                c.intrinsics.cy, c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2,
                c.distortion.k3);
  out += buf;
  if (!r.views.empty()) {
    const ViewResult& w = r.views[WorstViewIndex(r)];
    std::snprintf(buf, sizeof(buf), "worst view: %s (%.3f px)\n", BaseName(w.name).c_str(),
                  w.rms_px);
    out += buf;
  }
  for (const std::string& s : skipped) out += "skipped (board not found): " + s + "\n";
  return out;
}

nlohmann::json IntrinsicSummaryJson(const IntrinsicResult& r,
                                    const std::vector<std::string>& skipped) {
  nlohmann::json j = IntrinsicsJson(r.camera);
  j["rms_px"] = r.rms_px;
  j["skipped"] = skipped;
  j["views"] = nlohmann::json::array();
  for (const ViewResult& v : r.views)
    j["views"].push_back({{"name", v.name}, {"rms_px", v.rms_px}});
  return j;
}

Status WriteIntrinsicReportPng(const std::string& path, const IntrinsicResult& r,
                               const std::string& title) {
  ErrorBars bars;
  char buf[160];
  std::snprintf(buf, sizeof(buf), "%s: reprojection RMS per view (all: %.3f px)", title.c_str(),
                r.rms_px);
  bars.title = buf;
  for (const ViewResult& v : r.views) {
    bars.labels.push_back(BaseName(v.name));
    bars.rms_px.push_back(v.rms_px);
  }
  std::vector<cv::Mat> panels = {DrawErrorBars(bars, 640)};
  if (!r.views.empty()) {
    const ViewResult& w = r.views[WorstViewIndex(r)];
    WorstView view;
    std::snprintf(buf, sizeof(buf), "worst view %s, %.3f px", BaseName(w.name).c_str(), w.rms_px);
    view.title = buf;
    std::error_code ec;
    if (std::filesystem::is_regular_file(w.name, ec)) view.image = cv::imread(w.name);
    view.image_size = cv::Size(r.camera.image_width, r.camera.image_height);
    view.detected_px = w.detected_px;
    view.reprojected_px = w.reprojected_px;
    panels.push_back(DrawWorstView(view, 640));
  }
  return WritePanelsPng(path, panels);
}

}  // namespace mocap::calib
