// Wire-protocol throughput and the loopback latency of the whole server pipeline.
//   BM_EncodeFrame2D/41, BM_DecodeFrame2D/41: one Frame2D of 41 points.
//   BM_LoopbackLatency: 4 ServerLink clients x 41 markers at 120 Hz over 127.0.0.1 into an
//   in-process MocapServer (seq sync); counters latency_p50_ms / latency_p99_ms are the server's
//   figure (3D available minus the capture time of the group's last-arriving view; capture is
//   stamped just before SendFrame, so this is "Frame2D sent -> 3D point available").
//   floor_p50_ms / floor_p99_ms: bench/handoff_chain.h, the same threads and hand-offs with no
//   mocap work, fed at 120 Hz half a period after each of our groups in the same run, so both
//   see the same machine (on a shared VM the cost of a wake-up changes several-fold from one
//   minute to the next); p99_over_floor is ours divided by it.
#include <benchmark/benchmark.h>

#include <chrono>
#include <thread>

#include "bench/handoff_chain.h"
#include "client/net/server_link.h"
#include "common/protocol/codec.h"
#include "server/mocap_server.h"
#include "server/server_stats.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

protocol::Frame2D MakeFrame(int points) {
  protocol::Frame2D f;
  f.sequence = 12345;
  for (int i = 0; i < points; ++i) f.points.push_back({i, 100.5 + i, 200.25 + i, 12.f});
  return f;
}

void BM_EncodeFrame2D(benchmark::State& state) {
  const protocol::Message m = MakeFrame(static_cast<int>(state.range(0)));
  std::vector<uint8_t> out;
  for (auto _ : state) {
    out.clear();
    protocol::EncodeTo(m, &out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * out.size()));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeFrame2D)->Arg(41)->Arg(4096);

void BM_DecodeFrame2D(benchmark::State& state) {
  const std::vector<uint8_t> bytes = protocol::Encode(MakeFrame(static_cast<int>(state.range(0))));
  for (auto _ : state) {
    auto r = protocol::Decode(bytes);
    benchmark::DoNotOptimize(r.bytes_consumed);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DecodeFrame2D)->Arg(41)->Arg(4096);

void BM_LoopbackLatency(benchmark::State& state) {
  constexpr int kClients = 4, kMarkers = 41,
                kFrames = 1200;  // 10 s at 120 Hz: 12 samples above p99
  constexpr std::chrono::nanoseconds kPeriod(1'000'000'000 / 120);
  std::vector<Camera> cams;
  for (int i = 0; i < kClients; ++i) {
    const double a = 2 * M_PI * i / kClients;
    cams.push_back(testing::LookAtCamera({5 * std::cos(a), 5 * std::sin(a), 2}, {0, 0, 1}));
  }
  std::vector<Eigen::Vector3d> points;
  for (int m = 0; m < kMarkers; ++m) points.push_back({0.02 * m - 0.4, 0.01 * m, 0.5 + 0.02 * m});
  double p50 = 0, p99 = 0, groups = 0, floor_p50 = 0, floor_p99 = 0;
  for (auto _ : state) {
    bench::HandOffChain floor(kClients, protocol::Encode(MakeFrame(kMarkers)).size());
    ServerOptions options;
    options.bind_address = "127.0.0.1";
    options.port = 0;
    options.quiet = true;
    options.sync.mode = SyncMode::kSequence;
    options.sync.expect_cameras = kClients;
    MocapServer server(options);
    if (!server.Start().ok()) state.SkipWithError("cannot start the server");
    std::vector<std::unique_ptr<ServerLink>> links;
    for (int i = 0; i < kClients; ++i) {
      ServerLinkOptions o;
      o.port = server.port();
      o.client_name = "cam" + std::to_string(i);
      o.calibration = cams[i];
      links.push_back(std::make_unique<ServerLink>(o));
      links.back()->Start();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // connect + TimeSync
    auto next = std::chrono::steady_clock::now();
    for (int k = 0; k < kFrames; ++k) {
      next += kPeriod;
      std::this_thread::sleep_until(next);
      for (int i = 0; i < kClients; ++i) {
        protocol::Frame2D f;
        f.camera_id = i;
        f.sequence = k;
        for (int m = 0; m < kMarkers; ++m) {
          const auto px = cams[i].ProjectToPixel(points[m]);
          if (px) f.points.push_back({m, px->x(), px->y(), 10.f});
        }
        f.capture_t_ns = std::chrono::steady_clock::now().time_since_epoch().count();
        links[i]->SendFrame(std::move(f));
      }
      std::this_thread::sleep_until(next + kPeriod / 2);
      floor.SendGroup(k);
    }
    for (auto& l : links) l->FinishStream(kFrames, std::chrono::seconds(2));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    links.clear();
    server.Stop();
    const auto stats = server.stats().ToJson();
    p50 = stats["latency_p50_ms"].get<double>();
    p99 = stats["latency_p99_ms"].get<double>();
    groups = stats["groups_triangulated"].get<double>();
    std::vector<float> floor_ms;
    for (const int64_t ns : floor.Latencies()) floor_ms.push_back(static_cast<float>(ns * 1e-6));
    if (floor_ms.empty()) {
      state.SkipWithError("the hand-off chain delivered nothing");
      continue;
    }
    floor_p50 = Percentile(&floor_ms, 50);  // ranked as the server's stats rank ours
    floor_p99 = Percentile(&floor_ms, 99);
  }
  state.counters["latency_p50_ms"] = p50;
  state.counters["latency_p99_ms"] = p99;
  state.counters["groups_triangulated"] = groups;
  state.counters["floor_p50_ms"] = floor_p50;
  state.counters["floor_p99_ms"] = floor_p99;
  state.counters["p99_over_floor"] = floor_p99 > 0 ? p99 / floor_p99 : 0;
}
BENCHMARK(BM_LoopbackLatency)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace mocap

BENCHMARK_MAIN();
