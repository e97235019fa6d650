// Server-side cost of one synchronized group, without the network (the pipeline's work per
// group under scripts/load): N cameras on a 4 m ring looking at 50 markers in a 1 m box that
// sway 0.2 m at 0.5 Hz (as mocap-bench-load draws them), exact labelled projections.
//   BM_TriangulateDlt/N:      one N-view DLT (common/geometry/triangulation).
//   BM_TriangulateRobust/N:   the same through TriangulateRobust (all views agree: no search).
//   BM_ReconstructGroup/N:    GroupReconstructor::Reconstruct on a whole group of N views x 50
//                             markers, tracks live (steady state); items = groups.
//   BM_ReconstructAfterGap/N: the same for the first group after 60 groups no camera sent (a
//                             network stall): every track is lost and searched for again
//                             (MarkerLabeller::Reacquire); compare with BM_ReconstructGroup/N.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>

#include "common/geometry/robust_triangulation.h"
#include "server/reconstruction/group_reconstructor.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

constexpr int kMarkers = 50;
constexpr double kRateHz = 240;

std::vector<Camera> Ring(int n) {
  std::vector<Camera> cams;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    cams.push_back(testing::LookAtCamera({4 * std::cos(a), 4 * std::sin(a), 2.0}, {0, 0, 1}));
  }
  return cams;
}

std::vector<Eigen::Vector3d> MarkerLayout() {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<Eigen::Vector3d> points;
  for (int m = 0; m < kMarkers; ++m) points.emplace_back(u(rng), u(rng), 1.0 + u(rng));
  return points;
}

Group MakeGroup(const std::vector<Camera>& cams, const std::vector<Eigen::Vector3d>& layout,
                uint64_t sequence) {
  const double t_s = static_cast<double>(sequence) / kRateHz;
  const Eigen::Vector3d sway(0.2 * std::sin(2 * M_PI * 0.5 * t_s), 0, 0);
  Group group;
  group.sequence = sequence;
  for (size_t c = 0; c < cams.size(); ++c) {
    View view;
    view.camera_slot = static_cast<int>(c);
    view.frame.camera_id = static_cast<uint32_t>(c);
    view.frame.sequence = sequence;
    for (int m = 0; m < kMarkers; ++m) {
      const auto px = cams[c].ProjectToPixel(layout[m] + sway);
      if (px) view.frame.points.push_back({m, px->x(), px->y(), 10.f});
    }
    group.views.push_back(std::move(view));
  }
  return group;
}

std::vector<Observation> Observe(const std::vector<Camera>& cams, const Eigen::Vector3d& p) {
  std::vector<Observation> obs;
  for (const Camera& c : cams) obs.push_back({&c, *c.ProjectToPixel(p)});
  return obs;
}

void BM_TriangulateDlt(benchmark::State& state) {
  const std::vector<Camera> cams = Ring(static_cast<int>(state.range(0)));
  const std::vector<Observation> obs = Observe(cams, {0.1, 0.2, 1.1});
  for (auto _ : state) benchmark::DoNotOptimize(TriangulateDlt(obs));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TriangulateDlt)->Arg(2)->Arg(5)->Arg(16);

void BM_TriangulateRobust(benchmark::State& state) {
  const std::vector<Camera> cams = Ring(static_cast<int>(state.range(0)));
  const std::vector<Observation> obs = Observe(cams, {0.1, 0.2, 1.1});
  for (auto _ : state) benchmark::DoNotOptimize(TriangulateRobust(obs));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_TriangulateRobust)->Arg(5)->Arg(16);

void BM_ReconstructGroup(benchmark::State& state) {
  const std::vector<Camera> cams = Ring(static_cast<int>(state.range(0)));
  std::vector<const Camera*> by_slot;
  for (const Camera& c : cams) by_slot.push_back(&c);
  const std::vector<Eigen::Vector3d> layout = MarkerLayout();
  // The groups are made before timing; the first ones start the tracks (warm-up).
  std::vector<Group> groups;
  for (uint64_t k = 0; k < 480; ++k) groups.push_back(MakeGroup(cams, layout, k));
  GroupReconstructor reconstructor;
  for (size_t k = 0; k < 24; ++k) reconstructor.Reconstruct(groups[k], by_slot, kMarkers);
  size_t k = 24, triangulated = 0, frames = 0;
  for (auto _ : state) {
    const Frame3D frame = reconstructor.Reconstruct(groups[k], by_slot, kMarkers);
    for (const auto& marker : frame.markers) triangulated += marker.position_m.has_value();
    ++frames;
    if (++k == groups.size()) {
      // Start over with fresh tracks, outside the timing.
      state.PauseTiming();
      reconstructor = GroupReconstructor();
      for (k = 0; k < 24; ++k) reconstructor.Reconstruct(groups[k], by_slot, kMarkers);
      state.ResumeTiming();
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["markers_per_group"] = frames ? static_cast<double>(triangulated) / frames : 0;
}
BENCHMARK(BM_ReconstructGroup)->Arg(5)->Arg(16)->Unit(benchmark::kMicrosecond);

void BM_ReconstructAfterGap(benchmark::State& state) {
  const std::vector<Camera> cams = Ring(static_cast<int>(state.range(0)));
  std::vector<const Camera*> by_slot;
  for (const Camera& c : cams) by_slot.push_back(&c);
  const std::vector<Eigen::Vector3d> layout = MarkerLayout();
  constexpr uint64_t kWarmUp = 24, kGap = 60;
  GroupReconstructor warmed;
  for (uint64_t k = 0; k < kWarmUp; ++k)
    warmed.Reconstruct(MakeGroup(cams, layout, k), by_slot, kMarkers);
  const Group after_gap = MakeGroup(cams, layout, kWarmUp + kGap);
  size_t triangulated = 0, frames = 0;
  for (auto _ : state) {
    state.PauseTiming();
    GroupReconstructor reconstructor = warmed;
    state.ResumeTiming();
    const Frame3D frame = reconstructor.Reconstruct(after_gap, by_slot, kMarkers);
    for (const auto& marker : frame.markers) triangulated += marker.position_m.has_value();
    ++frames;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["markers_per_group"] = frames ? static_cast<double>(triangulated) / frames : 0;
}
BENCHMARK(BM_ReconstructAfterGap)->Arg(5)->Arg(16)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mocap

BENCHMARK_MAIN();
