// Groups the 2D frames of different cameras that belong to the same instant.
//
// Two modes: by sequence number (`--sync seq`, files and synthetic sources) or by capture time
// mapped to the server clock (`--sync time`): a view joins the open group whose time is within
// half a frame period. A group is ready as soon as every active camera has either contributed to
// it or already sent a later frame, or when its timeout (from its creation) runs out. Groups are
// released in order; a view for a group already released is late: counted, never mixed in live.
// A late view of one of the last kRememberedGroups groups released (seq: its key; time: the
// nearest within half a period) is kept with that group's key for the recording (TakeLate).
// With `expect_cameras` N set, groups are not ready early while fewer cameras are active than N
// minus the cameras that dropped or ended after sending frames (a camera that comes back is
// waited for again; one that left before its first frame does not count): N is for clients
// started a little apart, it does not make the others wait for a lost one.
//
// Seq mode, a camera that comes back (AddCamera on a slot it had before: the server gives a
// camera its slot back by name): a restarted client numbers its frames from 0 again. If its first
// frame after the return would be late, its sequence numbers are shifted from then on by the
// offset that puts that frame into the newest open group (or, with none open, the next group):
// a restarted source cannot be re-aligned with the others frame for frame, so it joins them "now".
// A return whose numbering still fits (a client that carried on counting) is not shifted.
//
// Units: ns (server steady clock). Threading: not thread-safe; the pipeline guards it with its
// mutex. Pure logic: no clock of its own, the caller passes `now_ns`.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "common/protocol/messages.h"

namespace mocap {

enum class SyncMode { kTime, kSequence };

struct SyncOptions {
  SyncMode mode = SyncMode::kTime;
  int64_t group_timeout_ns = 50'000'000;
  int64_t frame_period_ns = 0;  // 0: estimated from the cameras' capture times
  int expect_cameras = 0;       // 0: no waiting for cameras that have not connected yet
};

struct View {
  int camera_slot = 0;
  protocol::Frame2D frame;
  int64_t capture_server_t_ns = 0;  // frame.capture_t_ns mapped to the server clock
  int64_t arrival_t_ns = 0;
};

struct LateView {
  View view;
  int64_t group_key = 0;  // Group::key of the released group it belongs to
};

struct Group {
  int64_t key = 0;  // sequence (seq mode) or time of the first view (time mode)
  uint64_t sequence = 0;
  int64_t created_t_ns = 0;
  std::vector<View> views;  // in arrival order
};

class FrameSynchronizer {
 public:
  explicit FrameSynchronizer(SyncOptions options) : options_(options) {}

  void AddCamera(int slot);
  void RemoveCamera(int slot);                       // ended or disconnected: no longer waited for
  static constexpr size_t kRememberedGroups = 1024;  // about 8 s at 120 Hz
  static constexpr size_t kMaxLateKept = 4096;       // late views waiting for TakeLate
  // Returns false (and counts it) when the view is late or a duplicate.
  bool Add(View view, int64_t now_ns);
  // The late views of remembered groups since the last call, in arrival order.
  std::vector<LateView> TakeLate();
  // Whether TakeReady(now_ns) would return a group.
  bool AnyReady(int64_t now_ns) const;
  // Every group ready at `now_ns`, in order.
  std::vector<Group> TakeReady(int64_t now_ns);
  // Every open group, in order (at shutdown).
  std::vector<Group> TakeAll();
  // When the oldest open group times out; nullopt when there is none.
  std::optional<int64_t> NextDeadline() const;

  int64_t frame_period_ns() const;
  uint64_t late_frames() const { return late_; }
  uint64_t late_not_kept() const { return late_not_kept_; }  // beyond kMaxLateKept
  size_t open_groups() const { return groups_.size(); }

 private:
  struct CameraState {
    bool active = false;
    bool returned = false;  // came back: its next frame decides its sequence offset (seq mode)
    uint64_t sequence_offset = 0;  // added (mod 2^64) to its sequence numbers (seq mode)
    bool has_last = false;
    bool has_period_ref = false;  // last_t_ns/last_sequence are of this connection
    int64_t last_key = 0;
    int64_t last_t_ns = 0;
    uint64_t last_sequence = 0;
    double period_ns = 0;  // running estimate, 0 until two frames
  };
  int64_t HalfPeriod() const { return frame_period_ns() / 2; }
  bool IsComplete(const Group& group) const;
  bool IsReady(const Group& group, int64_t now_ns) const;  // complete or timed out
  // The group key of a view in seq mode, with its camera's offset (chosen here after a return).
  int64_t SequenceKey(const View& view);
  // The view's group (created if need be), or end() when it is late: then *late_key is its
  // sequence key (seq) or capture time (time).
  std::map<int64_t, Group>::iterator FindOrCreate(const View& view, int64_t* late_key);
  void UpdateCamera(const View& view, int64_t key);
  void Remember(const std::vector<Group>& released);
  // The key of the remembered released group a late view belongs to, if any.
  std::optional<int64_t> ReleasedGroupOf(const View& view, int64_t late_key) const;
  void KeepLate(View view, int64_t late_key);
  int ActiveCameras() const;
  int ExpectedCameras() const;  // expect_cameras minus the streaming cameras gone (not below 0)

  SyncOptions options_;
  std::map<int, CameraState> cameras_;
  std::map<int64_t, Group> groups_;
  bool released_any_ = false;
  int64_t last_released_key_ = 0;
  uint64_t late_ = 0;
  std::deque<int64_t> released_keys_;  // the last kRememberedGroups released, increasing
  std::vector<LateView> late_kept_;
  uint64_t late_not_kept_ = 0;
};

}  // namespace mocap
