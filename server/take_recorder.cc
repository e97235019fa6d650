#include "server/take_recorder.h"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "server/take/journal_file.h"
#include "server/take/journal_format.h"
#include "server/take/take_folder.h"

namespace mocap {
namespace {

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
int64_t UnixNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace

TakeRecorder::TakeRecorder(TakeRecorderOptions options) : options_(std::move(options)) {}

TakeRecorder::~TakeRecorder() { Shutdown(); }

void TakeRecorder::Start() {
  std::lock_guard<std::mutex> lock(mu_);
  if (thread_.joinable()) return;
  busy_ = options_.recover_on_start;  // WaitIdle() waits for the recovery too
  thread_ = std::thread([this] { Run(); });
}

void TakeRecorder::Push(Event event) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    queue_.push_back(std::move(event));
  }
  cv_.notify_one();
}

void TakeRecorder::StartTake() {
  std::lock_guard<std::mutex> lock(mu_);
  if (recording_.exchange(true)) return;
  queue_.push_back(StartRequest{});
  cv_.notify_one();
}

void TakeRecorder::StopTake() {
  std::lock_guard<std::mutex> lock(mu_);
  if (!recording_.exchange(false)) return;
  queue_.push_back(StopRequest{});
  cv_.notify_one();
}

void TakeRecorder::Shutdown() {
  StopTake();
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void TakeRecorder::WaitIdle() {
  std::unique_lock<std::mutex> lock(mu_);
  idle_cv_.wait(lock, [this] { return (queue_.empty() && !busy_) || !thread_.joinable(); });
}

void TakeRecorder::OnCamera(int slot, const std::string& name, const Camera& camera_m) {
  Push(CameraEvent{slot, name, camera_m});
}

void TakeRecorder::OnMarkerSet(const MarkerSet& set) { Push(MarkerSetEvent{set}); }

bool TakeRecorder::OnGroup(const Group& group, int64_t frame_period_ns) {
  if (!recording_.load(std::memory_order_relaxed)) return true;
  return PushBounded(GroupEvent{group, frame_period_ns}, &dropped_total_);
}

bool TakeRecorder::OnLateView(const LateView& view) {
  if (!recording_.load(std::memory_order_relaxed)) return true;
  return PushBounded(view, &dropped_late_total_);
}

bool TakeRecorder::PushBounded(Event event, std::atomic<uint64_t>* dropped) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (queued_groups_ >= options_.queue_capacity_groups) {
      ++*dropped;
      return false;
    }
    ++queued_groups_;
    queue_.push_back(std::move(event));
  }
  cv_.notify_one();
  return true;
}

std::vector<FinishedTake> TakeRecorder::finished_takes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return finished_;
}

void TakeRecorder::Log(const std::string& line) const {
  if (options_.log) return options_.log(line);
  // One write per line: the pipeline and the recorder log from their own threads.
  std::cerr << ("mocap-server: " + line + "\n") << std::flush;
}

void TakeRecorder::Run() {
  if (options_.recover_on_start) RecoverUnfinished();
  std::deque<Event> batch;
  std::vector<uint8_t> pending;
  while (true) {
    bool stopping = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      busy_ = false;
      if (queue_.empty()) idle_cv_.notify_all();
      const auto wake = std::chrono::milliseconds(std::max(1, options_.sync_interval_ms));
      cv_.wait_for(lock, wake, [this] { return stop_ || !queue_.empty(); });
      batch.swap(queue_);
      queued_groups_ = 0;
      busy_ = !batch.empty();
      stopping = stop_ && batch.empty();
    }
    for (Event& event : batch) Handle(event, &pending);
    batch.clear();
    Flush(&pending, false);
    if (stopping) break;
  }
  if (journal_) CloseTake();
  std::lock_guard<std::mutex> lock(mu_);
  busy_ = false;
  idle_cv_.notify_all();
}

void TakeRecorder::Handle(Event& event, std::vector<uint8_t>* pending) {
  if (std::holds_alternative<StartRequest>(event)) {
    Flush(pending, false);
    if (!journal_) OpenTake();
  } else if (std::holds_alternative<StopRequest>(event)) {
    Flush(pending, false);
    if (journal_) CloseTake();
  } else if (auto* camera = std::get_if<CameraEvent>(&event)) {
    if (journal_ && !take::AppendCamera(camera->slot, camera->name, camera->camera_m, pending)) {
      Log(take_dir_ + ": camera '" + camera->name + "' not journalled (breaks a protocol limit)");
    }
    cameras_[camera->slot] = std::move(*camera);
  } else if (auto* set = std::get_if<MarkerSetEvent>(&event)) {
    if (journal_) take::AppendMarkerSet(set->set, pending);
    marker_set_ = std::move(set->set);
  } else if (auto* group = std::get_if<GroupEvent>(&event)) {
    if (!journal_) return;
    uint32_t views = 0;
    for (const View& view : group->group.views) views += take::AppendView(view, pending);
    take::AppendGroupEnd({group->group.sequence, group->group.key, views, group->period_ns},
                         pending);
    if (group->period_ns > 0) last_period_ns_ = group->period_ns;
    ++take_groups_;
  } else if (auto* late = std::get_if<LateView>(&event)) {
    if (journal_ && take::AppendLateView(late->view, late->group_key, pending)) ++take_late_views_;
  }
}

void TakeRecorder::Flush(std::vector<uint8_t>* pending, bool sync) {
  if (!journal_) {
    pending->clear();
    return;
  }
  if (!pending->empty()) {
    Status written = journal_->Append(*pending);
    pending->clear();
    if (!written.ok()) {
      Log(written.error() + " (the take stops here; its journal is recovered at the next start)");
      failed_ = true;
      journal_.reset();
      return;
    }
  }
  const int64_t now = NowNs();
  if (sync || now - last_sync_ns_ >= int64_t{options_.sync_interval_ms} * 1'000'000) {
    if (Status synced = journal_->Sync(); !synced.ok()) Log(synced.error());
    last_sync_ns_ = now;
  }
}

void TakeRecorder::OpenTake() {
  auto dir = take::CreateTakeFolder(options_.out_dir, std::time(nullptr));
  if (!dir.ok()) return Log("cannot start a take: " + dir.error());
  auto journal = take::JournalFile::Create(take::JournalPath(*dir));
  if (!journal.ok()) return Log("cannot start a take: " + journal.error());
  journal_ = std::move(*journal);
  take_dir_ = *dir;
  take_groups_ = 0;
  take_late_views_ = 0;
  take_dropped_start_ = dropped_total_.load();
  take_late_dropped_start_ = dropped_late_total_.load();
  failed_ = false;
  std::vector<uint8_t> head;
  take::AppendJournalHeader(&head);
  const std::string name = std::filesystem::path(take_dir_).filename().string();
  take::AppendInfo({name, options_.sync_mode, options_.configured_period_ns, UnixNs()}, &head);
  for (const auto& [slot, c] : cameras_) take::AppendCamera(slot, c.name, c.camera_m, &head);
  if (marker_set_) take::AppendMarkerSet(*marker_set_, &head);
  Flush(&head, true);
  if (journal_) Log("take " + name + ": recording into " + take_dir_);
}

void TakeRecorder::CloseTake() {
  if (!journal_) return;
  const uint64_t dropped = dropped_total_.load() - take_dropped_start_;
  std::vector<uint8_t> tail;
  take::AppendTakeEnd({take_groups_, dropped, last_period_ns_, UnixNs()}, &tail);
  Flush(&tail, false);
  if (!journal_) return;  // the write failed
  {
    if (Status closed = journal_->Close(); !closed.ok()) Log(closed.error());
    journal_.reset();
  }
  if (dropped > 0) {
    Log(take_dir_ + ": " + std::to_string(dropped) +
        " frame groups dropped (the disk did not keep up)");
  }
  const uint64_t late_dropped = dropped_late_total_.load() - take_late_dropped_start_;
  if (take_late_views_ > 0 || late_dropped > 0) {
    Log(take_dir_ + ": " + std::to_string(take_late_views_) +
        " views came after their group was released: recorded, and in the exports (" +
        std::to_string(late_dropped) + " more dropped: the disk did not keep up)");
  }
  ExportAndRecord(take_dir_, false, dropped);
}

void TakeRecorder::ExportAndRecord(const std::string& dir, bool recovered, uint64_t dropped) {
  ExportOptions export_options;
  export_options.units = options_.units;
  auto loaded = LoadTake(dir, export_options);
  if (!loaded.ok()) return Log("cannot export the take: " + loaded.error());
  if (!loaded->backward_error.empty()) Log("no backward pass: " + loaded->backward_error);
  Status exported = WriteTakeExports(*loaded, options_.exports);
  if (!exported.ok()) Log("cannot export the take: " + exported.error());
  Status state = WriteTakeState(*loaded, recovered ? "recovered" : "finished");
  if (!state.ok()) Log(state.error());
  std::string formats;
  for (const std::string& f : options_.exports) formats += (formats.empty() ? "" : ",") + f;
  Log(std::string(recovered ? "recovered take " : "take ") + dir + ": " +
      std::to_string(loaded->take.frame_count()) + " frames of " +
      std::to_string(loaded->take.marker_count()) + " markers (" + formats +
      "); journal: " + loaded->scan.Describe());
  std::lock_guard<std::mutex> lock(mu_);
  finished_.push_back({dir, loaded->take.frame_count(), loaded->scan.groups, dropped, recovered});
}

void TakeRecorder::RecoverUnfinished() {
  for (const std::string& dir : take::FindUnfinishedTakes(options_.out_dir)) {
    Log("recovering the unfinished take " + dir);
    ExportAndRecord(dir, true, 0);
  }
}

}  // namespace mocap
