// The pipeline thread: groups complete on their last view, time out on the worker's own timer,
// views beyond the capacity are dropped and counted, and late views reach the recording.
#include "server/pipeline.h"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <vector>

#include "server/take/journal_file.h"
#include "server/take/take_folder.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

constexpr int64_t kMs = 1'000'000;

// Collects the frames the pipeline publishes; Wait blocks until `n` arrived or 5 s passed.
class FrameSink {
 public:
  void Add(const Frame3D& frame) {
    std::lock_guard<std::mutex> lock(mu_);
    frames_.push_back(frame);
    cv_.notify_all();
  }
  std::vector<Frame3D> Wait(size_t n) {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, std::chrono::seconds(5), [&] { return frames_.size() >= n; });
    return frames_;
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<Frame3D> frames_;
};

Pipeline::FrameArrived MakeFrame(int slot, uint64_t sequence) {
  protocol::Frame2D f;
  f.camera_id = slot;
  f.sequence = sequence;
  f.capture_t_ns = SteadyNowNs();
  f.points.push_back({0, 320.f, 240.f, 10.f});
  return {slot, f, 0, SteadyNowNs()};
}

struct PipelineFixture {
  explicit PipelineFixture(int64_t group_timeout_ns, size_t capacity = 8192,
                           TakeRecorder* recorder = nullptr)
      : pipeline(
            PipelineOptions{{SyncMode::kSequence, group_timeout_ns, 0, 0}, capacity, recorder}) {
    pipeline.SetFrameCallback([this](const Frame3D& f) { sink.Add(f); });
    pipeline.Start();
    for (int slot = 0; slot < 3; ++slot) {
      pipeline.Push(Pipeline::CameraJoined{slot, "cam" + std::to_string(slot),
                                           testing::LookAtCamera({3.0 * slot, -3, 2}, {0, 0, 1})});
    }
  }
  FrameSink sink;
  Pipeline pipeline;
};

TEST(Pipeline, AGroupIsProcessedWhenItsLastViewArrives) {
  PipelineFixture fx(/*group_timeout_ns=*/60'000 * kMs);  // never times out in this test
  for (int slot = 0; slot < 3; ++slot) EXPECT_TRUE(fx.pipeline.Push(MakeFrame(slot, 7)));
  const auto frames = fx.sink.Wait(1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].sequence, 7u);
  EXPECT_EQ(frames[0].views, 3);
}

TEST(Pipeline, AGroupAClientNeverCompletesTimesOut) {
  PipelineFixture fx(/*group_timeout_ns=*/20 * kMs);
  EXPECT_TRUE(fx.pipeline.Push(MakeFrame(0, 1)));
  EXPECT_TRUE(fx.pipeline.Push(MakeFrame(1, 1)));  // camera 2 never sends
  const auto frames = fx.sink.Wait(1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].views, 2);
}

TEST(Pipeline, ViewsBeyondTheCapacityAreDroppedAndCounted) {
  PipelineFixture fx(/*group_timeout_ns=*/60'000 * kMs, /*capacity=*/2);
  EXPECT_TRUE(fx.pipeline.Push(MakeFrame(0, 1)));
  EXPECT_TRUE(fx.pipeline.Push(MakeFrame(0, 2)));
  EXPECT_FALSE(fx.pipeline.Push(MakeFrame(0, 3)));  // groups 1 and 2 wait for cameras 1 and 2
  EXPECT_EQ(fx.pipeline.stats().ToJson()["frames_dropped"].get<uint64_t>(), 1u);
  fx.pipeline.Stop();  // releases the open groups
  EXPECT_EQ(fx.sink.Wait(2).size(), 2u);
}

TEST(Pipeline, ACameraLeavingReleasesTheGroupItHeldBack) {
  PipelineFixture fx(/*group_timeout_ns=*/60'000 * kMs);
  EXPECT_TRUE(fx.pipeline.Push(MakeFrame(0, 4)));
  EXPECT_TRUE(fx.pipeline.Push(MakeFrame(1, 4)));
  fx.pipeline.Push(Pipeline::CameraLeft{2});
  const auto frames = fx.sink.Wait(1);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].views, 2);
}

// Camera 2's view of group 1 comes after the group timed out: not used live, but journalled with
// the group, so the take's reader sees all three views.
TEST(Pipeline, ALateViewIsJournalledWithItsGroup) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("mocap_pipeline_late_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  TakeRecorderOptions options;
  options.out_dir = dir.string();
  options.sync_mode = SyncMode::kSequence;
  options.exports = {};
  options.log = [](const std::string&) {};
  TakeRecorder recorder(options);
  recorder.Start();
  recorder.StartTake();
  {
    PipelineFixture fx(/*group_timeout_ns=*/20 * kMs, 8192, &recorder);
    EXPECT_TRUE(fx.pipeline.Push(MakeFrame(0, 1)));
    EXPECT_TRUE(fx.pipeline.Push(MakeFrame(1, 1)));
    ASSERT_EQ(fx.sink.Wait(1).size(), 1u);  // released without camera 2
    EXPECT_TRUE(fx.pipeline.Push(MakeFrame(2, 1)));
    for (int slot = 0; slot < 3; ++slot) EXPECT_TRUE(fx.pipeline.Push(MakeFrame(slot, 2)));
    const auto frames = fx.sink.Wait(2);
    ASSERT_EQ(frames.size(), 2u);
    EXPECT_EQ(frames[0].views, 2);
    EXPECT_EQ(fx.pipeline.stats().ToJson()["frames_late"].get<uint64_t>(), 1u);
    fx.pipeline.Stop();
  }
  recorder.StopTake();
  recorder.WaitIdle();
  ASSERT_EQ(recorder.finished_takes().size(), 1u);
  auto file = take::MappedFile::Open(take::JournalPath(recorder.finished_takes()[0].dir));
  ASSERT_TRUE(file.ok()) << file.error();
  struct Views : take::JournalVisitor {
    void OnGroup(const Group& g, const take::GroupEnd&) override {
      views.push_back(g.views.size());
    }
    std::vector<size_t> views;
  } journal;
  const take::JournalScan scan = take::ScanJournal((*file)->data(), (*file)->size(), &journal);
  EXPECT_EQ(journal.views, (std::vector<size_t>{3, 3}));
  EXPECT_EQ(scan.late_views, 1u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mocap
