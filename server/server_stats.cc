#include "server/server_stats.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace mocap {
namespace {
constexpr size_t kMaxLatencySamples = 10'000'000;
}

double Percentile(std::vector<float>* values, double p) {
  if (values->empty()) return 0;
  std::sort(values->begin(), values->end());
  const double rank = p / 100.0 * static_cast<double>(values->size() - 1);
  return (*values)[static_cast<size_t>(std::lround(rank))];
}

void ServerStats::OnCameraJoined(int slot, const std::string& name) {
  Locked([&] {
    Camera& c = cameras_[slot];
    c.name = name;
    c.connected = true;
  });
}

void ServerStats::OnCameraLeft(int slot) {
  Locked([&] { cameras_[slot].connected = false; });
}

void ServerStats::OnFrame(int slot, int64_t capture_server_t_ns, int64_t clock_offset_ns) {
  Locked([&] {
    Camera& c = cameras_[slot];
    if (c.frames == 0) c.first_t_ns = capture_server_t_ns;
    c.last_t_ns = capture_server_t_ns;
    ++c.frames;
    ++c.window_frames;
    c.clock_offset_ms = clock_offset_ns * 1e-6;
    ++frames_received_;
  });
}

void ServerStats::OnGroup(const Frame3D& frame) {
  const double latency_ms = (frame.available_t_ns - frame.last_view_t_ns) * 1e-6;
  Locked([&] {
    ++groups_processed_;
    const int n = frame.triangulated();
    if (n > 0) ++groups_triangulated_;
    markers_total_ += n;
    window_markers_ += n;
    ++window_groups_;
    for (const Marker3D& m : frame.markers) {
      if (!m.position_m) continue;
      reprojection_sum_px_ += m.rms_reprojection_px;
      window_reprojection_sum_px_ += m.rms_reprojection_px;
      ++reprojection_count_;
      ++window_reprojection_count_;
    }
    if (latencies_ms_.size() < kMaxLatencySamples) latencies_ms_.push_back(latency_ms);
    window_latencies_ms_.push_back(latency_ms);
  });
}

uint64_t ServerStats::groups_processed() const {
  std::lock_guard<std::mutex> lock(mu_);
  return groups_processed_;
}

std::string ServerStats::StatusLine(int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mu_);
  const double window_s = window_start_ns_ == 0 ? 1.0 : (now_ns - window_start_ns_) * 1e-9;
  std::ostringstream oss;
  oss << std::fixed << std::setprecision(1);
  int connected = 0;
  for (const auto& [slot, c] : cameras_) connected += c.connected;
  oss << "cameras " << connected << " | fps";
  for (auto& [slot, c] : cameras_) {
    if (c.connected) oss << " " << c.name << " " << c.window_frames / std::max(window_s, 1e-3);
    c.window_frames = 0;
  }
  oss << std::setprecision(2) << " | markers "
      << (window_groups_ ? static_cast<double>(window_markers_) / window_groups_ : 0.0)
      << " | reproj "
      << (window_reprojection_count_ ? window_reprojection_sum_px_ / window_reprojection_count_
                                     : 0.0)
      << " px | offset ms";
  for (const auto& [slot, c] : cameras_) {
    if (c.connected) oss << " " << c.name << " " << c.clock_offset_ms;
  }
  oss << " | latency p50 " << Percentile(&window_latencies_ms_, 50) << " ms p99 "
      << Percentile(&window_latencies_ms_, 99) << " ms | late " << frames_late_ << " dropped "
      << frames_dropped_;
  window_latencies_ms_.clear();
  window_markers_ = window_groups_ = window_reprojection_count_ = 0;
  window_reprojection_sum_px_ = 0;
  window_start_ns_ = now_ns;
  return oss.str();
}

nlohmann::json ServerStats::ToJson() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<float> latencies = latencies_ms_;
  nlohmann::json j;
  j["latency_p50_ms"] = Percentile(&latencies, 50);
  j["latency_p99_ms"] = Percentile(&latencies, 99);
  j["latency_max_ms"] = latencies.empty() ? 0.0 : latencies.back();
  j["frames_received"] = frames_received_;
  j["frames_late"] = frames_late_;
  j["frames_dropped"] = frames_dropped_;
  j["groups_processed"] = groups_processed_;
  j["groups_triangulated"] = groups_triangulated_;
  j["markers_triangulated_mean"] =
      groups_processed_ ? static_cast<double>(markers_total_) / groups_processed_ : 0.0;
  j["reprojection_error_mean_px"] =
      reprojection_count_ ? reprojection_sum_px_ / reprojection_count_ : 0.0;
  nlohmann::json cameras = nlohmann::json::object();
  for (const auto& [slot, c] : cameras_) {
    const double span_s = (c.last_t_ns - c.first_t_ns) * 1e-9;
    nlohmann::json cam;
    cam["frames"] = c.frames;
    cam["fps"] = (c.frames > 1 && span_s > 0) ? (c.frames - 1) / span_s : 0.0;
    cam["clock_offset_ms"] = c.clock_offset_ms;
    cam["connected"] = c.connected;
    cameras[c.name] = cam;
  }
  j["cameras"] = cameras;
  return j;
}

}  // namespace mocap
