// Issue 10, "a client killed with SIGKILL mid-take": a real mocap-server (--record) and three
// real mocap-client processes rendering a static synthetic take over loopback.
//   1. --sync seq: cam2 is SIGKILLed 1.5 s in; the server logs the lost connection, keeps
//      triangulating from cam0 and cam1, and the take holds every frame they sent.
//   2. --sync time (live cameras): cam2 is SIGKILLed, then restarted 1 s later; it reconnects
//      under its name and is back in the 3D solution within 1 s of its start, measured from the
//      restart to the server-side arrival of its first labelled view that shares a frame group
//      with another camera's view (a triangulated group), read from the take journal.
//   3. --sync seq, restarted: the same bound (its sequence numbers restart at 0).
//   4. --sync seq: cam2 is stopped (SIGSTOP, a laptop that froze) for 1 s, then continued; its
//      frames of that second come after their groups timed out (200 ms), late: the take still
//      holds every frame of every camera, each in its group.
#include <gtest/gtest.h>

#include "tests/reliability/process_harness.h"

namespace mocap::reliability {
namespace {

// The bound; sanitizer builds run the client 2-15x slower, so they get 5 s.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr int64_t kRejoinBoundNs = 5'000'000'000;
#else
constexpr int64_t kRejoinBoundNs = 1'000'000'000;
#endif

struct KillRun {
  Studio studio{"client_kill"};
  std::string out = (studio.dir / "takes").string();
  std::string stats = (studio.dir / "stats.json").string();
  Child server;
  Child cams[3];
  Child restarted;
  int port = 0;
  int64_t kill_ns = 0, restart_ns = 0;

  // Starts the server and the cameras, kills cam2 1.5 s in; `restart_frames` > 0 restarts it
  // 1 s later for that many frames.
  void Run(const std::string& sync, int restart_frames) {
    std::vector<std::string> args = {"--sync", sync,      "--record", "--out",
                                     out,      "--stats", stats,      "--exit-when-done"};
    // seq: no group leaves before all three are in (else cam1/cam2's first frames are late).
    if (sync == "seq") args.insert(args.end(), {"--expect-cameras", "3"});
    server.Start(studio.ServerArgs(0, args), studio.Log("server.log"));
    port = ListeningPort(server);
    ASSERT_GT(port, 0) << server.Log();
    for (int i = 0; i < 3; ++i) {
      cams[i].Start(studio.ClientArgs(port, i), studio.Log("cam" + std::to_string(i) + ".log"));
    }
    ASSERT_TRUE(WaitForLog(server, "client 'cam2'", "calibrated, streaming", 5000ms))
        << server.Log();
    std::this_thread::sleep_for(1500ms);
    kill_ns = SteadyNs();
    cams[2].Signal(SIGKILL);
    ASSERT_TRUE(cams[2].Wait(2000ms).has_value());
    EXPECT_TRUE(WaitForLog(server, "client 'cam2'", "connection lost", 2000ms)) << server.Log();
    if (restart_frames > 0) {
      std::this_thread::sleep_for(1000ms);
      restarted.Start(studio.ClientArgs(port, 2, restart_frames), studio.Log("cam2_restarted.log"));
      restart_ns = restarted.start_ns();
    }
    for (int i = 0; i < 2; ++i) {
      ASSERT_TRUE(cams[i].Wait(20000ms).has_value()) << cams[i].Log();
      EXPECT_TRUE(cams[i].ExitedOk()) << cams[i].Log();
    }
    if (restart_frames > 0) {
      ASSERT_TRUE(restarted.Wait(10000ms).has_value());
      EXPECT_TRUE(restarted.ExitedOk()) << restarted.Log();
    }
    ASSERT_TRUE(server.Wait(15000ms).has_value()) << server.Log();
    EXPECT_TRUE(server.ExitedOk()) << server.Log();
  }
  std::optional<JournalSummary> Journal() const {
    const auto takes = take::ListTakes(out);
    if (takes.size() != 1) return std::nullopt;
    return SummarizeJournal(takes[0]);
  }
  // The restarted cam2's first labelled view in a group with another camera's view, in ns after
  // its restart; and how many of its views came after the restart.
  std::optional<int64_t> RejoinNs(const JournalSummary& journal, uint64_t* views_after) const {
    const auto& cam2 = journal.cameras.at("cam2");
    std::optional<int64_t> rejoined;
    *views_after = 0;
    for (size_t k = 0; k < cam2.arrival_ns.size(); ++k) {
      if (cam2.arrival_ns[k] < restart_ns) continue;
      ++*views_after;
      if (!rejoined && cam2.group_views[k] >= 2 && cam2.labelled_points[k] >= 2) {
        rejoined = cam2.arrival_ns[k] - restart_ns;
      }
    }
    return rejoined;
  }
};

TEST(ClientKill, OthersKeepTriangulatingAndTheTakeHoldsEveryFrameTheySent) {
  KillRun run;
  ASSERT_NO_FATAL_FAILURE(run.Run("seq", 0));
  const nlohmann::json figures = ReadJson(run.stats);
  ASSERT_TRUE(figures.contains("cameras")) << run.server.Log();
  EXPECT_EQ(figures["frames_late"], 0) << figures.dump();
  EXPECT_EQ(figures["frames_dropped"], 0) << figures.dump();
  const auto journal = run.Journal();
  ASSERT_TRUE(journal.has_value()) << run.server.Log();
  EXPECT_TRUE(journal->finished);
  EXPECT_EQ(journal->groups, static_cast<uint64_t>(Studio::kFrames));
  for (const char* name : {"cam0", "cam1"}) {
    ASSERT_TRUE(journal->cameras.count(name)) << name;
    EXPECT_EQ(journal->cameras.at(name).views, static_cast<uint64_t>(Studio::kFrames)) << name;
    EXPECT_EQ(figures["cameras"][name]["frames"], Studio::kFrames) << name;
  }
  // After the kill, cam0's frames were still triangulated (in groups with cam1's).
  const auto& cam0 = journal->cameras.at("cam0");
  int after_kill = 0, after_kill_triangulated = 0;
  for (size_t k = 0; k < cam0.arrival_ns.size(); ++k) {
    if (cam0.arrival_ns[k] <= run.kill_ns + 100'000'000) continue;
    ++after_kill;
    after_kill_triangulated += cam0.group_views[k] >= 2;
  }
  EXPECT_GT(after_kill, 200);
  EXPECT_EQ(after_kill_triangulated, after_kill);
  // --expect-cameras 3 does not make the others wait for the killed camera (the group timeout
  // under seq is 1 s): the whole run's latency stays far below it.
  std::cout << "latency p50 / p99 over the run: " << figures.value("latency_p50_ms", -1.0) << " / "
            << figures.value("latency_p99_ms", -1.0) << " ms\n";
  EXPECT_LT(figures.value("latency_p99_ms", 1e9), 500.0) << figures.dump();
}

TEST(ClientKill, AStoppedClientsLateFramesAreRecordedInTheirGroups) {
  Studio studio{"client_stop"};
  const std::string out = (studio.dir / "takes").string();
  const std::string stats = (studio.dir / "stats.json").string();
  Child server;
  server.Start(
      studio.ServerArgs(0, {"--sync", "seq", "--expect-cameras", "3", "--group-timeout-ms", "200",
                            "--record", "--out", out, "--stats", stats, "--exit-when-done"}),
      studio.Log("server.log"));
  const int port = ListeningPort(server);
  ASSERT_GT(port, 0) << server.Log();
  Child cams[3];
  for (int i = 0; i < 3; ++i) {
    cams[i].Start(studio.ClientArgs(port, i), studio.Log("cam" + std::to_string(i) + ".log"));
  }
  ASSERT_TRUE(WaitForLog(server, "client 'cam2'", "calibrated, streaming", 5000ms)) << server.Log();
  std::this_thread::sleep_for(1000ms);
  cams[2].Signal(SIGSTOP);
  std::this_thread::sleep_for(1000ms);
  cams[2].Signal(SIGCONT);
  for (Child& cam : cams) {
    ASSERT_TRUE(cam.Wait(20000ms).has_value()) << cam.Log();
    EXPECT_TRUE(cam.ExitedOk()) << cam.Log();
  }
  ASSERT_TRUE(server.Wait(15000ms).has_value()) << server.Log();
  EXPECT_TRUE(server.ExitedOk()) << server.Log();
  const nlohmann::json figures = ReadJson(stats);
  EXPECT_GT(figures.value("frames_late", 0), 10) << figures.dump();
  EXPECT_TRUE(HasLine(server.Log(), "views came after their group was released", ""))
      << server.Log();
  const auto takes = take::ListTakes(out);
  ASSERT_EQ(takes.size(), 1u);
  const auto journal = SummarizeJournal(takes[0]);
  ASSERT_TRUE(journal.has_value());
  EXPECT_EQ(journal->groups, static_cast<uint64_t>(Studio::kFrames));
  // Every frame each client sent is in the take: a client drops its own oldest frames when its
  // send queue is full, and says how many. Once under ASan the journal held 568 and 589 of
  // cam0's and cam1's 600 frames (the stopped cam2 all 600, each in a group of three); that
  // run's cause is not known (its logs went with the test's folder).
  for (int i = 0; i < 3; ++i) {
    const std::string name = "cam" + std::to_string(i);
    ASSERT_TRUE(journal->cameras.count(name)) << name;
    const auto& cam = journal->cameras.at(name);
    const std::optional<uint64_t> sent = FramesSent(cams[i].Log(), name);
    ASSERT_TRUE(sent.has_value()) << cams[i].Log();
    EXPECT_EQ(cam.views, *sent) << name << ": " << cams[i].Log();
  }
  // The stopped client's frames, late or not, each in its group with the other two cameras'.
  const auto& stopped = journal->cameras.at("cam2");
  EXPECT_EQ(stopped.views, static_cast<uint64_t>(Studio::kFrames));
  EXPECT_EQ(std::count(stopped.group_views.begin(), stopped.group_views.end(), 3u), Studio::kFrames)
      << "cam2: every view in a group of all three";
}

TEST(ClientKill, RestartedClientIsBackInTheSolutionWithinOneSecond) {
  KillRun run;
  ASSERT_NO_FATAL_FAILURE(run.Run("time", 200));
  EXPECT_NE(run.server.Log().find("client 'cam2'"), std::string::npos);
  const auto journal = run.Journal();
  ASSERT_TRUE(journal.has_value()) << run.server.Log();
  uint64_t views_after = 0;
  const auto rejoin_ns = run.RejoinNs(*journal, &views_after);
  EXPECT_GT(views_after, 150u);
  ASSERT_TRUE(rejoin_ns.has_value()) << run.server.Log();
  std::cout << "cam2 restart -> first triangulated group: " << *rejoin_ns * 1e-6 << " ms ("
            << ReadJson(run.stats).value("frames_late", -1) << " frames late in the run)\n";
  EXPECT_LT(*rejoin_ns, kRejoinBoundNs);
}

// With --sync seq (files and synthetic sources) a restarted client numbers its frames from 0
// again; the server shifts its numbers onto its own from its first frame back
// (server/frame_synchronizer.h), so it is back in triangulated groups like under --sync time.
TEST(ClientKill, RestartedClientRejoinsWithSyncSeq) {
  KillRun run;
  ASSERT_NO_FATAL_FAILURE(run.Run("seq", 200));
  const auto journal = run.Journal();
  ASSERT_TRUE(journal.has_value()) << run.server.Log();
  uint64_t views_after = 0;
  const auto rejoin_ns = run.RejoinNs(*journal, &views_after);
  EXPECT_GT(views_after, 150u) << ReadJson(run.stats).dump();
  ASSERT_TRUE(rejoin_ns.has_value()) << ReadJson(run.stats).dump();
  std::cout << "cam2 restart (seq) -> first triangulated group: " << *rejoin_ns * 1e-6 << " ms ("
            << ReadJson(run.stats).value("frames_late", -1) << " frames late in the run)\n";
  EXPECT_LT(*rejoin_ns, kRejoinBoundNs);
}

}  // namespace
}  // namespace mocap::reliability
