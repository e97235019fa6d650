// The server's running figures: per camera and in total, for the once-a-second status line and
// the `--stats FILE.json` written at exit.
//
// Latency of a group = server time when its 3D points are available minus the capture time
// (mapped to the server clock) of the group's LAST-arriving view. Measuring from the earliest
// view would include the cameras' start-up skew in seq mode rather than the pipeline's delay.
// Units: every JSON key names its unit (latency_p99_ms, fps, clock_offset_ms, ...).
// Threading: thread-safe (one mutex); the pipeline writes, the main thread reads.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/frame3d.h"

namespace mocap {

class ServerStats {
 public:
  void OnCameraJoined(int slot, const std::string& name);
  void OnCameraLeft(int slot);
  void OnFrame(int slot, int64_t capture_server_t_ns, int64_t clock_offset_ns);
  void OnLateFrame() { Locked([&] { ++frames_late_; }); }
  void OnDroppedFrame() { Locked([&] { ++frames_dropped_; }); }
  void OnGroup(const Frame3D& frame);

  // "cameras 3 | fps cam0 120.0 cam1 119.8 | markers 41 | reproj 0.12 px | offset cam0 0.01 ms
  //  | latency p50 0.30 ms p99 0.90 ms"; resets the once-a-second window.
  std::string StatusLine(int64_t now_ns);
  nlohmann::json ToJson() const;
  uint64_t groups_processed() const;

 private:
  struct Camera {
    std::string name;
    bool connected = false;
    uint64_t frames = 0;
    uint64_t window_frames = 0;
    int64_t first_t_ns = 0, last_t_ns = 0;
    double clock_offset_ms = 0;
  };
  template <typename F>
  void Locked(F f) {
    std::lock_guard<std::mutex> lock(mu_);
    f();
  }

  mutable std::mutex mu_;
  std::map<int, Camera> cameras_;
  uint64_t frames_received_ = 0, frames_late_ = 0, frames_dropped_ = 0;
  uint64_t groups_processed_ = 0, groups_triangulated_ = 0;
  uint64_t markers_total_ = 0;
  double reprojection_sum_px_ = 0;
  uint64_t reprojection_count_ = 0;
  std::vector<float> latencies_ms_;   // every group (capped)
  std::vector<float> window_latencies_ms_;
  uint64_t window_markers_ = 0, window_groups_ = 0;
  double window_reprojection_sum_px_ = 0;
  uint64_t window_reprojection_count_ = 0;
  int64_t window_start_ns_ = 0;
};

// The p-th percentile (0..100) of `values` (sorted in place); 0 when empty.
double Percentile(std::vector<float>* values, double p);

}  // namespace mocap
