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

void Pipeline::Start() { worker_ = std::thread([this] { Run(); }); }

void Pipeline::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

bool Pipeline::Push(Event event) {
  const bool is_frame = std::holds_alternative<FrameArrived>(event);
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (is_frame) {
      if (queued_frames_ >= options_.queue_capacity) {
        stats_.OnDroppedFrame();
        return false;
      }
      ++queued_frames_;
    }
    queue_.push_back(std::move(event));
  }
  cv_.notify_one();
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
  while (true) {
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      const auto deadline = sync_.NextDeadline();
      auto ready = [this] { return stop_ || !queue_.empty(); };
      if (deadline) {
        const auto wake = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(*deadline));
        cv_.wait_until(lock, wake, ready);
      } else {
        cv_.wait(lock, ready);
      }
      batch.swap(queue_);
      queued_frames_ = 0;
      stopping = stop_;
    }
    for (Event& event : batch) Handle(event);
    batch.clear();
    for (const Group& group : sync_.TakeReady(SteadyNowNs())) Process(group);
    period_ns_ = sync_.frame_period_ns();
    if (stopping) {
      for (const Group& group : sync_.TakeAll()) Process(group);
      return;
    }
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
    sync_.AddCamera(joined->slot);
    if (options_.recorder) options_.recorder->OnCamera(joined->slot, joined->name, joined->camera_m);
    stats_.OnCameraJoined(joined->slot, joined->name);
  } else if (auto* left = std::get_if<CameraLeft>(&event)) {
    sync_.RemoveCamera(left->slot);
    stats_.OnCameraLeft(left->slot);
  } else if (auto* set = std::get_if<MarkerSetDefined>(&event)) {
    marker_set_ = std::move(set->marker_set);
    reconstructor_.SetMarkerSet(*marker_set_);
    if (options_.recorder) options_.recorder->OnMarkerSet(*marker_set_);
  } else if (auto* frame = std::get_if<FrameArrived>(&event)) {
    View view;
    view.camera_slot = frame->slot;
    view.capture_server_t_ns = frame->frame.capture_t_ns + frame->clock_offset_ns;
    view.arrival_t_ns = frame->arrival_t_ns;
    for (const auto& p : frame->frame.points) max_label_seen_ = std::max(max_label_seen_, p.marker_index);
    view.frame = std::move(frame->frame);
    stats_.OnFrame(frame->slot, view.capture_server_t_ns, frame->clock_offset_ns);
    if (!sync_.Add(std::move(view), SteadyNowNs())) stats_.OnLateFrame();
  }
}

void Pipeline::Process(const Group& group) {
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
  if (options_.recorder) options_.recorder->OnGroup(group, sync_.frame_period_ns());
  if (callback_) callback_(*shared);
}

}  // namespace mocap
