// Issue 10, "the server killed with SIGKILL mid-take and restarted: clients reconnect by
// themselves". tests/server/take_kill_test.cc already covers the journal side with raw-socket
// clients (the killed take is read up to its last complete group and recovered at the next
// start); what it does not cover is real mocap-client processes reconnecting on their own. Here
// two mocap-clients stream a static synthetic take (--sync seq: they carry on with their own
// sequence numbers); the server (--record) is SIGKILLed 1.5 s in
// and restarted on the same port 0.5 s later: both clients reconnect without being restarted,
// calibrate again, and the new server triangulates their frames; the killed take is recovered.
#include <gtest/gtest.h>

#include "tests/reliability/process_harness.h"

namespace mocap::reliability {
namespace {

TEST(ServerRestart, ClientsReconnectByThemselvesAndStreamToTheNewServer) {
  Studio studio("server_restart", 3);  // cam0 and cam1 run: 120 degrees apart
  const std::string out = (studio.dir / "takes").string();
  const std::string stats = (studio.dir / "stats.json").string();
  const int port = FreePort();
  Child first;
  first.Start(
      studio.ServerArgs(port, {"--sync", "seq", "--record", "--out", out, "--expect-cameras", "2"}),
      studio.Log("server1.log"));
  ASSERT_EQ(ListeningPort(first), port) << first.Log();
  Child cams[2];
  for (int i = 0; i < 2; ++i)
    cams[i].Start(studio.ClientArgs(port, i), studio.Log("cam" + std::to_string(i) + ".log"));
  ASSERT_TRUE(WaitForLog(first, "client 'cam1'", "calibrated, streaming", 5000ms)) << first.Log();
  std::this_thread::sleep_for(1500ms);
  first.Signal(SIGKILL);
  ASSERT_TRUE(first.Wait(2000ms).has_value());
  std::this_thread::sleep_for(500ms);

  Child second;
  second.Start(studio.ServerArgs(port, {"--sync", "seq", "--record", "--out", out, "--stats", stats,
                                        "--exit-when-done", "--expect-cameras", "2"}),
               studio.Log("server2.log"));
  const int64_t restart_ns = second.start_ns();
  ASSERT_EQ(ListeningPort(second), port) << second.Log();
  for (const char* name : {"cam0", "cam1"}) {
    EXPECT_TRUE(
        WaitForLog(second, std::string("client '") + name + "'", "calibrated, streaming", 5000ms))
        << second.Log();
  }
  for (auto& cam : cams) {
    ASSERT_TRUE(cam.Wait(20000ms).has_value()) << cam.Log();
    EXPECT_TRUE(cam.ExitedOk()) << cam.Log();
  }
  ASSERT_TRUE(second.Wait(10000ms).has_value()) << second.Log();
  EXPECT_TRUE(second.ExitedOk()) << second.Log();
  EXPECT_NE(second.Log().find("recovered take"), std::string::npos) << second.Log();

  const nlohmann::json figures = ReadJson(stats);
  ASSERT_TRUE(figures.contains("cameras")) << second.Log();
  EXPECT_GT(figures["groups_triangulated"].get<int>(), 100) << figures.dump();
  EXPECT_EQ(figures["frames_late"].get<int>(), 0) << figures.dump();
  EXPECT_EQ(figures["frames_dropped"].get<int>(), 0) << figures.dump();
  const auto takes = take::ListTakes(out);
  ASSERT_EQ(takes.size(), 2u) << second.Log();  // the recovered one and the new one
  const std::string new_take = take::ReadTakeState(takes[0]) == "recovered" ? takes[1] : takes[0];
  EXPECT_EQ(take::ReadTakeState(takes[0] == new_take ? takes[1] : takes[0]), "recovered");
  const auto journal = SummarizeJournal(new_take);
  ASSERT_TRUE(journal.has_value());
  for (const char* name : {"cam0", "cam1"}) {
    ASSERT_TRUE(journal->cameras.count(name)) << name;
    const auto& cam = journal->cameras.at(name);
    EXPECT_GT(cam.views, 100u) << name;
    EXPECT_EQ(figures["cameras"][name]["frames"].get<uint64_t>(), cam.views) << name;
    std::optional<int64_t> first_triangulated;
    for (size_t k = 0; k < cam.arrival_ns.size() && !first_triangulated; ++k) {
      if (cam.group_views[k] >= 2) first_triangulated = cam.arrival_ns[k];
    }
    ASSERT_TRUE(first_triangulated.has_value()) << name;
    std::cout << name << ": server restart -> first triangulated group "
              << (*first_triangulated - restart_ns) * 1e-6 << " ms\n";
  }
}

}  // namespace
}  // namespace mocap::reliability
