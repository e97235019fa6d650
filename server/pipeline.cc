#include "server/pipeline.h"

#include <chrono>
#include <cmath>

namespace mocap {

int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

namespace {

// The group's capture time on the server clock (its views' mean), for the live filter.
int64_t MeanCaptureTimeNs(const Group& group) {
  if (group.views.empty()) return group.key;
  const int64_t first = group.views.front().capture_server_t_ns;
  int64_t sum_from_first = 0;
  for (const View& v : group.views) sum_from_first += v.capture_server_t_ns - first;
  return first + sum_from_first / static_cast<int64_t>(group.views.size());
}

}  // namespace

Pipeline::Pipeline(PipelineOptions options) : options_(options), sync_(options.sync) {
  if (options_.live_filter) live_filter_.emplace(*options_.live_filter);
}

Pipeline::~Pipeline() { Stop(); }

void Pipeline::Start() {
  worker_ = std::thread([this] { Run(); });
}

void Pipeline::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

bool Pipeline::Push(Event event) {
  if (auto* frame = std::get_if<FrameArrived>(&event)) return PushFrame(std::move(*frame));
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (auto* joined = std::get_if<CameraJoined>(&event)) sync_.AddCamera(joined->slot);
    if (auto* left = std::get_if<CameraLeft>(&event)) sync_.RemoveCamera(left->slot);
    queue_.push_back(std::move(event));
  }
  cv_.notify_one();
  return true;
}

bool Pipeline::PushFrame(FrameArrived frame) {
  View view;
  view.camera_slot = frame.slot;
  view.capture_server_t_ns = frame.frame.capture_t_ns + frame.clock_offset_ns;
  view.arrival_t_ns = frame.arrival_t_ns;
  view.frame = std::move(frame.frame);
  const int64_t capture_server_t_ns = view.capture_server_t_ns;
  bool added = false, wake = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (pending_views_ >= options_.queue_capacity) {
      stats_.OnDroppedFrame();
      return false;
    }
    const int64_t now_ns = SteadyNowNs();
    added = sync_.Add(std::move(view), now_ns);
    if (added) ++pending_views_;
    wake = added && sync_.AnyReady(now_ns);
  }
  if (wake) cv_.notify_one();
  stats_.OnFrame(frame.slot, capture_server_t_ns, frame.clock_offset_ns);
  if (!added) stats_.OnLateFrame();
  return true;
}

std::shared_ptr<const Frame3D> Pipeline::LatestFrame() const {
  std::lock_guard<std::mutex> lock(latest_mu_);
  return latest_;
}

double Pipeline::FrameRateHz() const {
  const int64_t period = period_ns_.load();
  if (period <= 0) return 0;
  const double hz = 1e9 / static_cast<double>(period);
  const double whole = std::round(hz);
  return std::abs(hz - whole) <= 0.01 * whole ? whole : hz;
}

void Pipeline::Run() {
  std::deque<Event> batch;
  std::vector<Group> groups;
  std::vector<LateView> late;
  while (true) {
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      // A group created after this point times out no earlier than now + its timeout, so a
      // wake-up at that bound at the latest means a new group never has to wake the worker.
      const int64_t now_ns = SteadyNowNs();
      int64_t wake_ns = now_ns + options_.sync.group_timeout_ns;
      if (const auto deadline = sync_.NextDeadline()) wake_ns = std::min(wake_ns, *deadline);
      cv_.wait_until(lock, std::chrono::steady_clock::time_point(std::chrono::nanoseconds(wake_ns)),
                     [&] { return stop_ || !queue_.empty() || sync_.AnyReady(SteadyNowNs()); });
      batch.swap(queue_);
      stopping = stop_;
      groups = stopping ? sync_.TakeAll() : sync_.TakeReady(SteadyNowNs());
      for (const Group& group : groups) pending_views_ -= group.views.size();
      late = sync_.TakeLate();  // their groups are released: in `groups` or before
      period_ns_ = sync_.frame_period_ns();
    }
    for (Event& event : batch) Handle(event);
    batch.clear();
    for (const Group& group : groups) Process(group);
    if (options_.recorder) {
      for (const LateView& view : late) options_.recorder->OnLateView(view);
    }
    if (stopping) return;
  }
}

void Pipeline::Handle(Event& event) {
  if (auto* joined = std::get_if<CameraJoined>(&event)) {
    const size_t slot = static_cast<size_t>(joined->slot);
    if (cameras_.size() <= slot) {
      cameras_.resize(slot + 1);
      camera_ptrs_.resize(slot + 1, nullptr);
    }
    cameras_[slot] = std::make_unique<Camera>(joined->camera_m);
    camera_ptrs_[slot] = cameras_[slot].get();
    if (options_.recorder)
      options_.recorder->OnCamera(joined->slot, joined->name, joined->camera_m);
    stats_.OnCameraJoined(joined->slot, joined->name);
  } else if (std::get_if<CameraLeft>(&event)) {
    // The synchronizer stopped waiting for it in Push; the stats follow in order here.
    stats_.OnCameraLeft(std::get<CameraLeft>(event).slot);
  } else if (auto* set = std::get_if<MarkerSetDefined>(&event)) {
    marker_set_ = std::move(set->marker_set);
    reconstructor_.SetMarkerSet(*marker_set_);
    if (options_.recorder) options_.recorder->OnMarkerSet(*marker_set_);
  }
}

void Pipeline::Process(const Group& group) {
  for (const View& view : group.views) {
    for (const auto& p : view.frame.points)
      max_label_seen_ = std::max(max_label_seen_, p.marker_index);
  }
  const int marker_count = marker_set_ ? marker_set_->size() : max_label_seen_ + 1;
  Frame3D frame = reconstructor_.Reconstruct(group, camera_ptrs_, marker_count);
  if (live_filter_) live_filter_->Apply(&frame, MeanCaptureTimeNs(group));  // labeller saw raw
  frame.available_t_ns = SteadyNowNs();
  auto shared = std::make_shared<const Frame3D>(std::move(frame));
  {
    std::lock_guard<std::mutex> lock(latest_mu_);
    latest_ = shared;
  }
  stats_.OnGroup(*shared);
  if (options_.recorder) options_.recorder->OnGroup(group, period_ns_.load());
  if (callback_) callback_(*shared);
}

}  // namespace mocap
