// The server's recorder: journals takes into take folders (take/take_folder.h) as the data
// arrives, and exports each take when it stops.
//
// Control: StartTake() / StopTake() may be called from any thread (the window's keys 2 and 3,
// a client's Control message, --record for the whole run); they only queue a request and never
// wait for the disk. A take's folder is created and its journal opened on the recorder's thread.
// Feeding: the pipeline worker calls OnCamera / OnMarkerSet / OnGroup. The recorder remembers
// the latest calibration of every camera and the marker set, so a take started later still
// begins with them. Groups are copied into a bounded queue (`queue_capacity_groups`); when the
// disk cannot keep up, further groups are dropped and counted (TakeEnd, take.json and a log
// line say how many), so nothing ever blocks the pipeline or a session. Views that came after
// their group was released (OnLateView) are journalled as LateView records, in the same queue.
// Writing: one thread. Every batch of queued events is written with write(2) before the thread
// sleeps again (so each group is in the kernel within one batch, typically < 1 ms after its
// release); fdatasync every `sync_interval_ms` and when the take stops. A SIGKILL therefore loses
// at most the last incomplete record; a power cut at most the last sync interval.
// Stop: TakeEnd, fdatasync, then the take is exported (formats in `exports`) into its folder.
// Recovery: Start() first recovers every unfinished take under `out_dir` (on its thread).
// Threading: all public functions are thread-safe. Failure: errors are logged (naming the
// folder) and the take is closed; the server keeps running.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"
#include "server/export/take_export.h"
#include "server/frame_synchronizer.h"

namespace mocap {

namespace take {
class JournalFile;
}

struct TakeRecorderOptions {
  std::string out_dir;
  std::vector<std::string> exports = {"trc", "csv", "c3d", "bvh"};
  LengthUnit units = LengthUnit::kMillimetre;
  SyncMode sync_mode = SyncMode::kTime;
  int64_t configured_period_ns = 0;  // the server's --rate, 0: estimated
  size_t queue_capacity_groups = 4096;
  int sync_interval_ms = 1000;
  bool recover_on_start = true;
  std::function<void(const std::string&)> log;  // default: stderr
};

struct FinishedTake {
  std::string dir;
  int frames = 0;
  uint64_t groups = 0;
  uint64_t dropped_groups = 0;
  bool recovered = false;  // an unfinished take found at start
};

class TakeRecorder {
 public:
  explicit TakeRecorder(TakeRecorderOptions options);
  ~TakeRecorder();  // Shutdown()
  TakeRecorder(const TakeRecorder&) = delete;
  TakeRecorder& operator=(const TakeRecorder&) = delete;

  void Start();      // starts the thread (which first recovers unfinished takes)
  void StartTake();  // no-op while a take is being recorded
  void StopTake();   // no-op when idle
  bool recording() const { return recording_.load(); }
  // Stops the take in progress (exporting it), writes everything queued and joins the thread.
  void Shutdown();
  // Blocks until every request queued so far (and the exports they cause) is done.
  void WaitIdle();

  void OnCamera(int slot, const std::string& name, const Camera& camera_m);
  void OnMarkerSet(const MarkerSet& set);
  // Copies `group` when a take is being recorded; false when the queue was full (dropped).
  bool OnGroup(const Group& group, int64_t frame_period_ns);
  // A view that came after its group was released (already given to OnGroup): journalled as a
  // LateView, which the export merges into the group. Same queue and bound as OnGroup.
  bool OnLateView(const LateView& view);

  std::vector<FinishedTake> finished_takes() const;
  uint64_t dropped_groups() const { return dropped_total_.load(); }

 private:
  struct StartRequest {};
  struct StopRequest {};
  struct CameraEvent {
    int slot;
    std::string name;
    Camera camera_m;
  };
  struct MarkerSetEvent {
    MarkerSet set;
  };
  struct GroupEvent {
    Group group;
    int64_t period_ns;
  };
  using Event =
      std::variant<StartRequest, StopRequest, CameraEvent, MarkerSetEvent, GroupEvent, LateView>;

  void Push(Event event);
  // A group or late view: dropped and counted in `dropped` when the queue is full.
  bool PushBounded(Event event, std::atomic<uint64_t>* dropped);
  void Run();
  void Handle(Event& event, std::vector<uint8_t>* pending);
  void OpenTake();
  void CloseTake();
  void Flush(std::vector<uint8_t>* pending, bool sync);
  void RecoverUnfinished();
  void ExportAndRecord(const std::string& dir, bool recovered, uint64_t dropped);
  void Log(const std::string& line) const;

  const TakeRecorderOptions options_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::condition_variable idle_cv_;
  std::deque<Event> queue_;
  size_t queued_groups_ = 0;
  bool busy_ = false;
  bool stop_ = false;
  std::thread thread_;
  std::atomic<bool> recording_{false};
  std::atomic<uint64_t> dropped_total_{0};       // groups
  std::atomic<uint64_t> dropped_late_total_{0};  // late views
  std::vector<FinishedTake> finished_;           // guarded by mu_

  // Recorder thread only.
  std::map<int, CameraEvent> cameras_;
  std::optional<MarkerSet> marker_set_;
  std::unique_ptr<take::JournalFile> journal_;
  std::string take_dir_;
  uint64_t take_groups_ = 0;
  uint64_t take_late_views_ = 0;
  uint64_t take_dropped_start_ = 0;
  uint64_t take_late_dropped_start_ = 0;
  int64_t last_period_ns_ = 0;
  int64_t last_sync_ns_ = 0;
  bool failed_ = false;
};

}  // namespace mocap
