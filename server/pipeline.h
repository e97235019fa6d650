// The server's processing stage, off the network threads: one worker thread fed by a bounded
// queue of events from the sessions (a camera joined/left, a 2D frame, the marker set defined).
// It synchronizes frames into groups, triangulates each group, publishes the latest Frame3D
// (std::shared_ptr<const Frame3D>, for the renderer), updates the stats and keeps the recording.
// Live filter (PipelineOptions::live_filter, mocap-server --filter one-euro): the published
// Frame3D (LatestFrame, the frame callback, the stats) is One-Euro filtered per marker; the
// labeller works on the raw positions and the recorder journals the raw 2D groups, so the
// journal and the exports stay raw. Views that arrive after their group was released are not
// used live but are journalled (FrameSynchronizer::TakeLate), so the exports have them.
//
// Frames go into the synchronizer on the pushing (network) thread, under the pipeline's mutex; the
// worker is woken only when a group is ready (its last view arrived) or for a camera or
// marker-set event, so a group costs one thread hand-off (network thread -> worker), not one per
// view, and is triangulated the moment its last view arrives. Timeouts are the worker's own
// timed wait. Views waiting beyond `queue_capacity` are dropped and counted (a session never
// blocks); camera and marker-set events are never dropped.
// Units: cameras in metres; times in ns on the server's steady clock.
// Threading: Push*, LatestFrame, stats() and the accessors are thread-safe; Stop() drains the
// queue, releases every open group and joins the worker.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>
#include <vector>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"
#include "server/export/filters.h"
#include "server/frame3d.h"
#include "server/frame_synchronizer.h"
#include "server/reconstruction/group_reconstructor.h"
#include "server/server_stats.h"
#include "server/take_recorder.h"

namespace mocap {

struct PipelineOptions {
  SyncOptions sync;
  size_t queue_capacity = 8192;  // views waiting in the synchronizer
  TakeRecorder* recorder = nullptr;  // not owned; fed cameras, marker set and every group
  std::optional<MarkerOneEuroOptions> live_filter;  // filters the published frames (not the journal)
};

class Pipeline {
 public:
  struct CameraJoined {
    int slot;
    std::string name;
    Camera camera_m;
  };
  struct CameraLeft {
    int slot;
  };
  struct FrameArrived {
    int slot;
    protocol::Frame2D frame;
    int64_t clock_offset_ns;  // server minus client
    int64_t arrival_t_ns;
  };
  struct MarkerSetDefined {
    MarkerSet marker_set;
  };
  using Event = std::variant<CameraJoined, CameraLeft, FrameArrived, MarkerSetDefined>;

  explicit Pipeline(PipelineOptions options);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void Start();
  void Stop();
  // Returns false when a frame was dropped because the queue is full.
  bool Push(Event event);

  std::shared_ptr<const Frame3D> LatestFrame() const;
  // Called on the worker thread for every group, after LatestFrame is updated. Set before Start.
  void SetFrameCallback(std::function<void(const Frame3D&)> callback) {
    callback_ = std::move(callback);
  }
  ServerStats& stats() { return stats_; }
  // Estimated (or configured) frame rate, Hz; rounded to an integer when within 1 %.
  double FrameRateHz() const;

 private:
  bool PushFrame(FrameArrived frame);
  void Run();
  void Handle(Event& event);
  void Process(const Group& group);

  const PipelineOptions options_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Event> queue_;  // camera and marker-set events
  FrameSynchronizer sync_;   // guarded by mu_
  size_t pending_views_ = 0;  // in sync_, not yet taken by the worker
  bool stop_ = false;
  std::thread worker_;

  // Worker thread only (and after Stop).
  std::vector<std::unique_ptr<Camera>> cameras_;  // by slot
  std::vector<const Camera*> camera_ptrs_;
  std::optional<MarkerSet> marker_set_;
  GroupReconstructor reconstructor_;  // 2D views -> 3D markers (pipeline thread)
  std::optional<LiveMarkerFilter> live_filter_;  // --filter: on the published frames only
  int max_label_seen_ = -1;
  std::function<void(const Frame3D&)> callback_;

  mutable std::mutex latest_mu_;
  std::shared_ptr<const Frame3D> latest_;
  std::atomic<int64_t> period_ns_{0};
  ServerStats stats_;
};

int64_t SteadyNowNs();

}  // namespace mocap
