#include "server/frame_synchronizer.h"

#include <algorithm>
#include <cmath>

namespace mocap {
namespace {
constexpr int64_t kDefaultPeriodNs = 1'000'000'000 / 120;
}

void FrameSynchronizer::AddCamera(int slot) {
  auto [it, is_new] = cameras_.try_emplace(slot);
  CameraState& c = it->second;
  if (!is_new && !c.active) {
    c.returned = true;
    c.has_period_ref = false;
  }
  c.active = true;
}

void FrameSynchronizer::RemoveCamera(int slot) {
  auto it = cameras_.find(slot);
  if (it != cameras_.end()) it->second.active = false;
}

int FrameSynchronizer::ActiveCameras() const {
  int n = 0;
  for (const auto& [slot, c] : cameras_) n += c.active;
  return n;
}

int FrameSynchronizer::ExpectedCameras() const {
  // Gone: dropped or ended after streaming. A client that left before its first frame (refused,
  // or closed for not reading) was never one of the N.
  int gone = 0;
  for (const auto& [slot, c] : cameras_) gone += !c.active && c.has_last;
  return std::max(0, options_.expect_cameras - gone);
}

int64_t FrameSynchronizer::frame_period_ns() const {
  if (options_.frame_period_ns > 0) return options_.frame_period_ns;
  double best = 0;
  for (const auto& [slot, c] : cameras_) {
    if (c.period_ns > 0 && (best == 0 || c.period_ns < best)) best = c.period_ns;
  }
  return best > 0 ? static_cast<int64_t>(best) : kDefaultPeriodNs;
}

void FrameSynchronizer::UpdateCamera(const View& view, int64_t key) {
  CameraState& c = cameras_[view.camera_slot];
  if (c.has_period_ref && view.frame.sequence > c.last_sequence) {
    const double dt = static_cast<double>(view.capture_server_t_ns - c.last_t_ns) /
                      static_cast<double>(view.frame.sequence - c.last_sequence);
    if (dt > 0) c.period_ns = c.period_ns == 0 ? dt : 0.9 * c.period_ns + 0.1 * dt;
  }
  c.has_last = true;
  c.has_period_ref = true;
  c.last_key = std::max(c.last_key, key);
  c.last_t_ns = view.capture_server_t_ns;
  c.last_sequence = view.frame.sequence;
}

int64_t FrameSynchronizer::SequenceKey(const View& view) {
  CameraState& c = cameras_[view.camera_slot];
  if (c.returned) {
    c.returned = false;
    const auto raw_key = static_cast<int64_t>(view.frame.sequence + c.sequence_offset);
    if (released_any_ && raw_key <= last_released_key_) {
      // Unsigned: wraps instead of overflowing on a client's wild sequence numbers.
      const uint64_t target = groups_.empty() ? static_cast<uint64_t>(last_released_key_) + 1
                                              : static_cast<uint64_t>(groups_.rbegin()->first);
      c.sequence_offset = target - view.frame.sequence;
    }
  }
  return static_cast<int64_t>(view.frame.sequence + c.sequence_offset);
}

std::map<int64_t, Group>::iterator FrameSynchronizer::FindOrCreate(const View& view,
                                                                   int64_t* late_key) {
  if (options_.mode == SyncMode::kSequence) {
    const int64_t key = SequenceKey(view);
    if (released_any_ && key <= last_released_key_) {
      *late_key = key;
      return groups_.end();
    }
    auto it = groups_.try_emplace(key).first;
    it->second.key = key;
    it->second.sequence = static_cast<uint64_t>(key);  // the server's numbering, not a client's
    return it;
  }
  const int64_t t = view.capture_server_t_ns;
  const int64_t half = HalfPeriod();
  // The nearest open group within half a period.
  auto best = groups_.end();
  for (auto it = groups_.lower_bound(t - half); it != groups_.end() && it->first <= t + half;
       ++it) {
    if (best == groups_.end() || std::llabs(it->first - t) < std::llabs(best->first - t)) best = it;
  }
  if (best != groups_.end()) return best;
  if (released_any_ && t <= last_released_key_ + half) {
    *late_key = t;
    return groups_.end();
  }
  auto it = groups_.try_emplace(t).first;
  it->second.key = t;
  it->second.sequence = view.frame.sequence;
  return it;
}

bool FrameSynchronizer::Add(View view, int64_t now_ns) {
  int64_t late_key = 0;
  auto it = FindOrCreate(view, &late_key);
  if (it == groups_.end()) {
    ++late_;
    KeepLate(std::move(view), late_key);
    return false;
  }
  Group& group = it->second;
  for (const View& v : group.views) {
    if (v.camera_slot == view.camera_slot) {
      ++late_;  // a second view of the same camera in one group: never mixed in
      return false;
    }
  }
  if (group.views.empty()) group.created_t_ns = now_ns;
  UpdateCamera(view, group.key);
  group.views.push_back(std::move(view));
  return true;
}

bool FrameSynchronizer::IsComplete(const Group& group) const {
  if (ActiveCameras() < ExpectedCameras()) return false;
  for (const auto& [camera_slot, c] : cameras_) {
    if (!c.active) continue;
    const int slot = camera_slot;  // a structured binding cannot be captured (C++17, clang)
    const bool contributed = std::any_of(group.views.begin(), group.views.end(),
                                         [&](const View& v) { return v.camera_slot == slot; });
    const bool passed = c.has_last && c.last_key > group.key;
    if (!contributed && !passed) return false;
  }
  return true;
}

bool FrameSynchronizer::IsReady(const Group& group, int64_t now_ns) const {
  return now_ns - group.created_t_ns >= options_.group_timeout_ns || IsComplete(group);
}

bool FrameSynchronizer::AnyReady(int64_t now_ns) const {
  return std::any_of(groups_.begin(), groups_.end(),
                     [&](const auto& entry) { return IsReady(entry.second, now_ns); });
}

std::vector<Group> FrameSynchronizer::TakeReady(int64_t now_ns) {
  // The newest ready group releases every older one with it (groups leave in order).
  auto last_ready = groups_.end();
  for (auto it = groups_.begin(); it != groups_.end(); ++it) {
    if (IsReady(it->second, now_ns)) last_ready = it;
  }
  std::vector<Group> ready;
  if (last_ready == groups_.end()) return ready;
  const auto end = std::next(last_ready);
  for (auto it = groups_.begin(); it != end; ++it) ready.push_back(std::move(it->second));
  groups_.erase(groups_.begin(), end);
  released_any_ = true;
  last_released_key_ = ready.back().key;
  Remember(ready);
  return ready;
}

std::vector<Group> FrameSynchronizer::TakeAll() {
  std::vector<Group> all;
  for (auto& [key, g] : groups_) all.push_back(std::move(g));
  groups_.clear();
  if (!all.empty()) {
    released_any_ = true;
    last_released_key_ = all.back().key;
  }
  Remember(all);
  return all;
}

void FrameSynchronizer::Remember(const std::vector<Group>& released) {
  for (const Group& g : released) released_keys_.push_back(g.key);
  while (released_keys_.size() > kRememberedGroups) released_keys_.pop_front();
}

std::optional<int64_t> FrameSynchronizer::ReleasedGroupOf(const View& view,
                                                          int64_t late_key) const {
  if (options_.mode == SyncMode::kSequence) {
    if (std::binary_search(released_keys_.begin(), released_keys_.end(), late_key)) return late_key;
    return std::nullopt;
  }
  const int64_t t = view.capture_server_t_ns;
  const int64_t half = HalfPeriod();
  std::optional<int64_t> best;
  for (auto it = std::lower_bound(released_keys_.begin(), released_keys_.end(), t - half);
       it != released_keys_.end() && *it <= t + half; ++it) {
    if (!best || std::llabs(*it - t) < std::llabs(*best - t)) best = *it;
  }
  return best;
}

void FrameSynchronizer::KeepLate(View view, int64_t late_key) {
  const std::optional<int64_t> group_key = ReleasedGroupOf(view, late_key);
  if (!group_key) return;
  if (late_kept_.size() >= kMaxLateKept) {
    ++late_not_kept_;
    return;
  }
  late_kept_.push_back({std::move(view), *group_key});
}

std::vector<LateView> FrameSynchronizer::TakeLate() {
  std::vector<LateView> late;
  late.swap(late_kept_);
  return late;
}

std::optional<int64_t> FrameSynchronizer::NextDeadline() const {
  std::optional<int64_t> deadline;
  for (const auto& [key, g] : groups_) {
    const int64_t d = g.created_t_ns + options_.group_timeout_ns;
    if (!deadline || d < *deadline) deadline = d;
  }
  return deadline;
}

}  // namespace mocap
