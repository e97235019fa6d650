#include "server/frame_synchronizer.h"

#include <gtest/gtest.h>

namespace mocap {
namespace {

View MakeView(int slot, uint64_t sequence, int64_t t_ns) {
  View v;
  v.camera_slot = slot;
  v.frame.sequence = sequence;
  v.capture_server_t_ns = t_ns;
  return v;
}

constexpr int64_t kMs = 1'000'000;

TEST(FrameSynchronizer, SeqGroupIsReadyWhenEveryCameraReported) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  EXPECT_TRUE(sync.Add(MakeView(0, 5, 0), 0));
  EXPECT_FALSE(sync.AnyReady(1));
  EXPECT_TRUE(sync.TakeReady(1).empty());
  EXPECT_TRUE(sync.Add(MakeView(1, 5, 3), 2));
  EXPECT_TRUE(sync.AnyReady(2));
  const auto ready = sync.TakeReady(2);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].sequence, 5u);
  EXPECT_EQ(ready[0].views.size(), 2u);
  EXPECT_EQ(ready[0].views.back().camera_slot, 1);  // arrival order
}

TEST(FrameSynchronizer, ACameraThatSkippedAFrameDoesNotStallIt) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  sync.Add(MakeView(0, 1, 0), 0);
  sync.Add(MakeView(1, 2, 0), 0);  // camera 1 lost frame 1
  const auto ready = sync.TakeReady(0);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].sequence, 1u);
  sync.Add(MakeView(0, 2, 0), 0);
  EXPECT_EQ(sync.TakeReady(0).size(), 1u);
}

TEST(FrameSynchronizer, TimeoutReleasesAndLateFramesAreCounted) {
  FrameSynchronizer sync({SyncMode::kSequence, 100 * kMs, 0, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  sync.Add(MakeView(0, 1, 0), 0);
  EXPECT_FALSE(sync.AnyReady(99 * kMs));
  EXPECT_TRUE(sync.TakeReady(99 * kMs).empty());
  ASSERT_EQ(sync.NextDeadline().value_or(-1), 100 * kMs);
  EXPECT_TRUE(sync.AnyReady(100 * kMs));
  EXPECT_EQ(sync.TakeReady(100 * kMs).size(), 1u);
  EXPECT_FALSE(sync.Add(MakeView(1, 1, 0), 101 * kMs));
  EXPECT_EQ(sync.late_frames(), 1u);
  EXPECT_FALSE(sync.Add(MakeView(1, 0, 0), 101 * kMs));
  EXPECT_EQ(sync.late_frames(), 2u);
}

// A late view is not mixed in live, but kept with its released group's key for the recording;
// one whose group never existed, or is no longer remembered, is not.
TEST(FrameSynchronizer, SeqLateViewsOfReleasedGroupsAreKeptWithTheirKey) {
  FrameSynchronizer sync({SyncMode::kSequence, 100 * kMs, 0, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  sync.Add(MakeView(0, 1, 0), 0);
  ASSERT_EQ(sync.TakeReady(100 * kMs).size(), 1u);
  EXPECT_FALSE(sync.Add(MakeView(1, 1, 0), 101 * kMs));
  EXPECT_FALSE(sync.Add(MakeView(1, 0, 0), 101 * kMs));  // group 0 was never formed
  const std::vector<LateView> late = sync.TakeLate();
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].group_key, 1);
  EXPECT_EQ(late[0].view.camera_slot, 1);
  EXPECT_EQ(sync.late_frames(), 2u);
  EXPECT_TRUE(sync.TakeLate().empty());

  const uint64_t last = 1 + FrameSynchronizer::kRememberedGroups;
  for (uint64_t seq = 2; seq <= last; ++seq) {
    sync.Add(MakeView(0, seq, 0), 0);
    sync.Add(MakeView(1, seq, 0), 0);
    ASSERT_EQ(sync.TakeReady(0).size(), 1u);
  }
  EXPECT_FALSE(sync.Add(MakeView(1, 1, 0), 0));  // forgotten: group 1 is too old
  // Kept though that group has camera 0 already: the journal's reader refuses the second one.
  EXPECT_FALSE(sync.Add(MakeView(0, last, 0), 0));
  const std::vector<LateView> kept = sync.TakeLate();
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(kept[0].group_key, static_cast<int64_t>(last));
}

TEST(FrameSynchronizer, TimeLateViewsJoinTheNearestReleasedGroup) {
  FrameSynchronizer sync({SyncMode::kTime, 50 * kMs, 10 * kMs, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  sync.Add(MakeView(0, 0, 100 * kMs), 0);
  sync.Add(MakeView(0, 1, 110 * kMs), 0);
  ASSERT_EQ(sync.TakeReady(60 * kMs).size(), 2u);
  EXPECT_FALSE(sync.Add(MakeView(1, 7, 111 * kMs), 60 * kMs));
  EXPECT_FALSE(sync.Add(MakeView(1, 8, 80 * kMs), 60 * kMs));  // no group within 5 ms
  const std::vector<LateView> late = sync.TakeLate();
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].group_key, 110 * kMs);
}

TEST(FrameSynchronizer, RemovedCamerasAreNotWaitedFor) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  sync.Add(MakeView(0, 1, 0), 0);
  EXPECT_TRUE(sync.TakeReady(0).empty());
  sync.RemoveCamera(1);
  EXPECT_EQ(sync.TakeReady(0).size(), 1u);
}

TEST(FrameSynchronizer, ExpectCamerasHoldsGroupsUntilTimeout) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 2});
  sync.AddCamera(0);
  sync.Add(MakeView(0, 0, 0), 0);
  EXPECT_TRUE(sync.TakeReady(500 * kMs).empty());
  sync.AddCamera(1);
  sync.Add(MakeView(1, 0, 0), 600 * kMs);
  EXPECT_EQ(sync.TakeReady(600 * kMs).size(), 1u);
}

TEST(FrameSynchronizer, TimeModeGroupsWithinHalfAPeriod) {
  const int64_t period = 10 * kMs;
  FrameSynchronizer sync({SyncMode::kTime, 50 * kMs, period, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  sync.Add(MakeView(0, 100, 1000 * kMs), 0);
  sync.Add(MakeView(1, 7, 1000 * kMs + 4 * kMs), 0);  // within 5 ms: same group
  auto ready = sync.TakeReady(0);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].views.size(), 2u);
  sync.Add(MakeView(0, 101, 1010 * kMs), 0);
  sync.Add(MakeView(1, 8, 1016 * kMs), 0);  // 6 ms away: its own group
  EXPECT_EQ(sync.open_groups(), 2u);
  EXPECT_FALSE(sync.Add(MakeView(1, 6, 1000 * kMs), 0));  // already released: late
  ready = sync.TakeAll();
  ASSERT_EQ(ready.size(), 2u);
  EXPECT_EQ(ready[0].views.size(), 1u);
}

TEST(FrameSynchronizer, EstimatesThePeriodFromCaptureTimes) {
  FrameSynchronizer sync({SyncMode::kTime, 50 * kMs, 0, 0});
  sync.AddCamera(0);
  for (int i = 0; i < 10; ++i) sync.Add(MakeView(0, i, i * 20 * kMs), 0);
  EXPECT_EQ(sync.frame_period_ns(), 20 * kMs);
}

// A restarted client numbers its frames from 0 again (seq mode): its first frame after the return
// goes into the newest open group, the next ones follow from there.
TEST(FrameSynchronizer, SeqReturnedCameraJoinsTheNewestOpenGroup) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  for (uint64_t s = 0; s < 10; ++s) {
    sync.Add(MakeView(0, s, 0), 0);
    sync.Add(MakeView(1, s, 0), 0);
  }
  EXPECT_EQ(sync.TakeReady(0).size(), 10u);
  sync.RemoveCamera(1);
  sync.Add(MakeView(0, 10, 0), 0);
  EXPECT_EQ(sync.TakeReady(0).size(), 1u);  // not waited for
  sync.Add(MakeView(0, 11, 0), 0);
  sync.Add(MakeView(0, 12, 0), 0);
  sync.AddCamera(1);  // back, restarted
  EXPECT_TRUE(sync.Add(MakeView(1, 0, 0), 0));
  EXPECT_TRUE(sync.Add(MakeView(0, 13, 0), 0));
  EXPECT_TRUE(sync.Add(MakeView(1, 1, 0), 0));
  const auto ready = sync.TakeReady(0);
  ASSERT_EQ(ready.size(), 3u);
  EXPECT_EQ(ready[0].sequence, 11u);
  EXPECT_EQ(ready[0].views.size(), 1u);
  EXPECT_EQ(ready[1].sequence, 12u);
  ASSERT_EQ(ready[1].views.size(), 2u);
  EXPECT_EQ(ready[1].views[1].frame.sequence, 0u);  // the view keeps the client's number
  EXPECT_EQ(ready[2].sequence, 13u);
  EXPECT_EQ(ready[2].views.size(), 2u);
  EXPECT_EQ(sync.late_frames(), 0u);
}

TEST(FrameSynchronizer, SeqReturnedCameraWithNoOpenGroupJoinsTheNextOne) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  for (uint64_t s = 0; s < 5; ++s) sync.Add(MakeView(0, s, 0), 0);
  sync.RemoveCamera(1);
  EXPECT_EQ(sync.TakeReady(0).size(), 5u);
  sync.AddCamera(1);
  EXPECT_TRUE(sync.Add(MakeView(1, 0, 0), 0));
  EXPECT_TRUE(sync.Add(MakeView(0, 5, 0), 0));
  const auto ready = sync.TakeReady(0);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].sequence, 5u);
  EXPECT_EQ(ready[0].views.size(), 2u);
}

// A client that reconnected without restarting carries on with its numbers: not shifted.
TEST(FrameSynchronizer, SeqReturnedCameraThatKeptCountingIsNotShifted) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 0});
  sync.AddCamera(0);
  sync.AddCamera(1);
  sync.Add(MakeView(0, 0, 0), 0);
  sync.Add(MakeView(1, 0, 0), 0);
  EXPECT_EQ(sync.TakeReady(0).size(), 1u);
  sync.RemoveCamera(1);
  sync.Add(MakeView(0, 1, 0), 0);
  sync.Add(MakeView(0, 2, 0), 0);
  sync.Add(MakeView(0, 3, 0), 0);
  sync.AddCamera(1);
  EXPECT_TRUE(sync.Add(MakeView(1, 2, 0), 0));  // group 3 is the newest, 2 still open
  const auto all = sync.TakeAll();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[1].sequence, 2u);
  EXPECT_EQ(all[1].views.size(), 2u);
}

// --expect-cameras counts the cameras that connected and have not dropped or ended: a dropped one
// is not waited for; once it is back, groups wait for it again.
TEST(FrameSynchronizer, ExpectCamerasDoesNotWaitForADroppedCamera) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 3});
  for (int slot = 0; slot < 3; ++slot) sync.AddCamera(slot);
  for (int slot = 0; slot < 3; ++slot) sync.Add(MakeView(slot, 0, 0), 0);
  EXPECT_EQ(sync.TakeReady(0).size(), 1u);
  sync.RemoveCamera(2);
  sync.Add(MakeView(0, 1, 0), 0);
  sync.Add(MakeView(1, 1, 0), 0);
  EXPECT_EQ(sync.TakeReady(1 * kMs).size(), 1u);  // not 1000 ms later
  sync.AddCamera(2);
  sync.Add(MakeView(0, 2, 0), 0);
  sync.Add(MakeView(1, 2, 0), 0);
  EXPECT_TRUE(sync.TakeReady(1 * kMs).empty());  // waits for camera 2 again
  sync.Add(MakeView(2, 2, 0), 0);
  EXPECT_EQ(sync.TakeReady(1 * kMs).size(), 1u);
}

// A client that calibrated and was closed before sending a frame (one that did not read its
// replies) is not one of the N: the real cameras still wait for each other.
TEST(FrameSynchronizer, ExpectCamerasIgnoresACameraGoneBeforeItsFirstFrame) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 2});
  sync.AddCamera(0);
  sync.AddCamera(5);
  sync.RemoveCamera(5);  // closed, no frame sent
  sync.Add(MakeView(0, 0, 0), 0);
  EXPECT_TRUE(sync.TakeReady(1 * kMs).empty());  // camera 1 has not connected yet
  sync.AddCamera(1);
  sync.Add(MakeView(1, 0, 0), 0);
  const auto ready = sync.TakeReady(2 * kMs);
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_EQ(ready[0].views.size(), 2u);
}

TEST(FrameSynchronizer, ExpectCamerasCountsAnEndedCameraAsGone) {
  FrameSynchronizer sync({SyncMode::kSequence, 1000 * kMs, 0, 2});
  sync.AddCamera(0);
  sync.AddCamera(1);
  sync.Add(MakeView(0, 0, 0), 0);
  sync.Add(MakeView(1, 0, 0), 0);
  EXPECT_EQ(sync.TakeReady(0).size(), 1u);
  sync.RemoveCamera(1);  // EndOfStream
  sync.Add(MakeView(0, 1, 0), 0);
  EXPECT_EQ(sync.TakeReady(0).size(), 1u);
  sync.AddCamera(2);  // a new camera is waited for like any connected one
  sync.Add(MakeView(0, 2, 0), 0);
  EXPECT_TRUE(sync.TakeReady(0).empty());
  sync.Add(MakeView(2, 2, 0), 0);
  EXPECT_EQ(sync.TakeReady(0).size(), 1u);
}

}  // namespace
}  // namespace mocap
