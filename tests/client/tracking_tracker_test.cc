// The concentric-search tracker on synthetic sequences of anti-aliased discs (RenderDisc): accuracy
// frame to frame, clean and noisy; a marker leaving the frame and coming back; two crossing
// markers; a marker vanishing next to another; initialization from approximate positions.
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "client/tracking/marker_tracker.h"
#include "client/tracking/threshold.h"
#include "common/synth/disc_renderer.h"

namespace mocap {
namespace {

using Path = std::function<Eigen::Vector2d(int frame)>;
constexpr double kHidden = -1e9;  // a path returning this x is not drawn in that frame

cv::Mat RenderFrame(const std::vector<Path>& paths, int frame, double radius, double noise_sigma,
                    cv::Size size = {640, 480}) {
  cv::Mat grey(size, CV_8UC1, cv::Scalar(0));
  for (const Path& path : paths) {
    const Eigen::Vector2d c = path(frame);
    if (c.x() != kHidden) RenderDisc(&grey, c, radius);
  }
  if (noise_sigma <= 0) return grey;
  cv::Mat noise(grey.size(), CV_16SC1);
  cv::randn(noise, 10, noise_sigma);
  cv::Mat noisy;
  cv::add(grey, noise, noisy, cv::noArray(), CV_8UC1);
  return noisy;
}

std::vector<MarkerTracker::NamedPosition> InitialPositions(const std::vector<Path>& paths) {
  std::vector<MarkerTracker::NamedPosition> positions;
  for (size_t i = 0; i < paths.size(); ++i) {
    positions.push_back({"m" + std::to_string(i), paths[i](0)});
  }
  return positions;
}

// Curved paths (constant acceleration plus a slow circle) spread over the image.
std::vector<Path> MovingPaths(int count, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Path> paths;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d start(80 + 100 * (i % 5) + 10 * u(*rng),
                                80 + 90 * (i / 5) + 10 * u(*rng));
    const Eigen::Vector2d velocity(u(*rng), u(*rng));  // stays inside 640x480
    const double phase = 3 * u(*rng);
    paths.push_back([=](int f) {
      return Eigen::Vector2d(
          start + velocity * f +
          6 * Eigen::Vector2d(std::cos(0.1 * f + phase), std::sin(0.1 * f + phase)));
    });
  }
  return paths;
}

double MaxErrorOverSequence(double noise_sigma, uint64_t seed) {
  std::mt19937 rng(seed);
  cv::theRNG().state = seed;
  const auto paths = MovingPaths(20, &rng);
  cv::Mat first = RenderFrame(paths, 0, 3.5, noise_sigma);
  MarkerTracker tracker({}, AutoThreshold(first));
  tracker.Initialize(first, InitialPositions(paths));
  double worst = 0;
  for (int f = 1; f < 60; ++f) {
    const auto& markers = tracker.Track(RenderFrame(paths, f, 3.5, noise_sigma));
    for (size_t i = 0; i < paths.size(); ++i) {
      EXPECT_EQ(markers[i].state, TrackState::kTracked) << "frame " << f << " marker " << i;
      worst = std::max(worst, (markers[i].position_px - paths[i](f)).norm());
    }
  }
  return worst;
}

TEST(MarkerTracker, CleanDiscsCentroidErrorBelowFiveHundredths) {
  EXPECT_LT(MaxErrorOverSequence(0, 21), 0.05);
}

TEST(MarkerTracker, NoisyDiscsCentroidErrorBelowTwoTenths) {
  EXPECT_LT(MaxErrorOverSequence(3, 22), 0.2);
}

TEST(MarkerTracker, MarkerLeavingTheFrameIsMissingThenReacquired) {
  // Marker 0 runs right out of a 640-wide frame at 3 px/frame, turns at x = 690, comes back.
  const Path leaving = [](int f) {
    return Eigen::Vector2d(f <= 30 ? 600 + 3 * f : 690 - 3 * (f - 30), 200 + 0.5 * f);
  };
  const Path still = [](int) { return Eigen::Vector2d(300, 200); };
  const std::vector<Path> paths = {leaving, still};
  MarkerTracker tracker({}, 8);
  tracker.Initialize(RenderFrame(paths, 0, 4, 0), InitialPositions(paths));
  int missing_frames = 0, reacquired_frame = -1;
  for (int f = 1; f <= 70; ++f) {
    const auto& markers = tracker.Track(RenderFrame(paths, f, 4, 0));
    if (markers[0].state == TrackState::kTracked) {
      EXPECT_LT((markers[0].position_px - leaving(f)).norm(), 0.05) << "frame " << f;
    } else {
      ++missing_frames;
      EXPECT_EQ(markers[0].state, TrackState::kMissing);
    }
    if (markers[0].reacquired) reacquired_frame = f;
    EXPECT_EQ(markers[1].state, TrackState::kTracked);
  }
  EXPECT_GE(missing_frames, 20);  // out from about frame 12 to about frame 49
  EXPECT_GT(reacquired_frame, 40);
  EXPECT_LT(reacquired_frame, 55);
  EXPECT_EQ(tracker.markers()[0].state, TrackState::kTracked);
  EXPECT_FALSE(tracker.markers()[0].identity_sure);  // re-acquired: its name is a guess
  EXPECT_TRUE(tracker.markers()[1].identity_sure);
}

TEST(MarkerTracker, CrossingMarkersKeepIdentityAndMergeIsFlagged) {
  const Path a = [](int f) { return Eigen::Vector2d(100.3 + 4 * f, 100.2 + 2 * f); };
  const Path b = [](int f) { return Eigen::Vector2d(300.1 - 4 * f, 100.7 + 2 * f); };
  const std::vector<Path> paths = {a, b};
  MarkerTracker tracker({}, 8);
  tracker.Initialize(RenderFrame(paths, 0, 4, 0), InitialPositions(paths));
  int merged_frames = 0;
  for (int f = 1; f <= 50; ++f) {
    const auto& markers = tracker.Track(RenderFrame(paths, f, 4, 0));
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d truth = paths[i](f);
      if (markers[i].state == TrackState::kTracked) {
        EXPECT_LT((markers[i].position_px - truth).norm(), 0.05) << "frame " << f << " m" << i;
      } else {
        EXPECT_EQ(markers[i].state, TrackState::kMerged) << "frame " << f << " m" << i;
        EXPECT_LT((markers[i].position_px - truth).norm(), 0.2) << "prediction, frame " << f;
      }
    }
    const bool merged = markers[0].state == TrackState::kMerged;
    merged_frames += merged ? 1 : 0;
    EXPECT_EQ(markers[0].state, markers[1].state) << "frame " << f;
    // The merged blob is reported once, as merged (the server may use it), never as unclaimed.
    ASSERT_EQ(tracker.merged_blobs().size(), merged ? 1u : 0u) << "frame " << f;
    if (merged) {
      const Eigen::Vector2d midpoint = (a(f) + b(f)) / 2;
      EXPECT_LT((tracker.merged_blobs()[0].centroid_px - midpoint).norm(), 0.1) << "frame " << f;
    }
    EXPECT_TRUE(tracker.unclaimed_blobs().empty()) << "frame " << f;
  }
  EXPECT_GE(merged_frames, 1);
  EXPECT_LE(merged_frames, 4);
  EXPECT_EQ(tracker.markers()[0].state, TrackState::kTracked);
  EXPECT_EQ(tracker.markers()[1].state, TrackState::kTracked);
}

TEST(MarkerTracker, VanishedMarkerDoesNotStealItsNeighboursBlob) {
  const Path a = [](int f) {
    return f >= 5 && f < 10 ? Eigen::Vector2d(kHidden, 0) : Eigen::Vector2d(200.4, 150.2);
  };
  const Path b = [](int) { return Eigen::Vector2d(210.1, 151.3); };
  const std::vector<Path> paths = {a, b};
  MarkerTracker tracker({}, 8);
  tracker.Initialize(RenderFrame(paths, 0, 3, 0), InitialPositions(paths));
  for (int f = 1; f < 15; ++f) {
    const auto& markers = tracker.Track(RenderFrame(paths, f, 3, 0));
    const bool hidden = f >= 5 && f < 10;
    EXPECT_EQ(markers[0].state, hidden ? TrackState::kMissing : TrackState::kTracked) << f;
    EXPECT_EQ(markers[1].state, TrackState::kTracked) << f;
    EXPECT_LT((markers[1].position_px - b(f)).norm(), 0.05) << f;
  }
}

// Which of two crossing markers leaves the merge is the constant-velocity guess: right here (see
// CrossingMarkersKeepIdentityAndMergeIsFlagged), but in a real take often not, so from the merge
// on neither is sure of its name.
TEST(MarkerTracker, MarkersLeavingAMergeAreNoLongerSure) {
  const Path a = [](int f) { return Eigen::Vector2d(100.3 + 4 * f, 100.2 + 2 * f); };
  const Path b = [](int f) { return Eigen::Vector2d(300.1 - 4 * f, 100.7 + 2 * f); };
  const std::vector<Path> paths = {a, b};
  MarkerTracker tracker({}, 8);
  tracker.Initialize(RenderFrame(paths, 0, 4, 0), InitialPositions(paths));
  bool merged_yet = false;
  for (int f = 1; f <= 50; ++f) {
    const auto& markers = tracker.Track(RenderFrame(paths, f, 4, 0));
    merged_yet = merged_yet || markers[0].state == TrackState::kMerged;
    for (int i = 0; i < 2; ++i) {
      if (markers[i].state != TrackState::kTracked) continue;
      EXPECT_EQ(markers[i].identity_sure, !merged_yet) << "frame " << f << " m" << i;
    }
  }
  EXPECT_TRUE(merged_yet);
}

// A marker hidden next to a neighbour searches from where it was, finds the neighbour's blob
// (nearer the neighbour, which keeps it) and searches again: the next blob out is taken, but
// not as surely its own (it is another marker nobody tracks here).
TEST(MarkerTracker, ABlobFoundInASecondSearchIsNotSurelyTheMarkers) {
  const Eigen::Vector2d at(200.4, 150.2);
  const Path hidden_from_5 = [&](int f) { return f >= 5 ? Eigen::Vector2d(kHidden, 0) : at; };
  const Path neighbour = [&](int) { return Eigen::Vector2d(at.x() + 5.5, at.y()); };
  const Path untracked = [&](int) { return Eigen::Vector2d(at.x() - 6.1, at.y()); };
  const std::vector<Path> paths = {hidden_from_5, neighbour, untracked};
  MarkerTracker tracker({}, 8);
  tracker.Initialize(RenderFrame(paths, 0, 2, 0), {{"hidden", at}, {"neighbour", neighbour(0)}});
  for (int f = 1; f < 5; ++f) {
    const auto& markers = tracker.Track(RenderFrame(paths, f, 2, 0));
    ASSERT_EQ(markers[0].state, TrackState::kTracked) << "frame " << f;
    EXPECT_TRUE(markers[0].identity_sure) << "frame " << f;
  }
  const auto& markers = tracker.Track(RenderFrame(paths, 5, 2, 0));
  EXPECT_EQ(markers[1].state, TrackState::kTracked);
  EXPECT_TRUE(markers[1].identity_sure);
  EXPECT_LT((markers[1].position_px - neighbour(5)).norm(), 0.05);
  ASSERT_EQ(markers[0].state, TrackState::kTracked);  // on the untracked marker's blob
  EXPECT_LT((markers[0].position_px - untracked(5)).norm(), 0.05);
  EXPECT_FALSE(markers[0].identity_sure);
}

// A fix 4 px from where a still marker was predicted is plausible (max_innovation_px 6) and
// taken, but beyond sure_innovation_px (3): at 120 Hz that is most often a neighbour's blob.
TEST(MarkerTracker, AFixFarFromThePredictionIsNotSure) {
  const Path jumps = [](int f) { return Eigen::Vector2d(f < 10 ? 200.4 : 204.4, 150.2); };
  MarkerTracker tracker({}, 8);
  tracker.Initialize(RenderFrame({jumps}, 0, 2, 0), InitialPositions({jumps}));
  for (int f = 1; f <= 12; ++f) {
    const auto& marker = tracker.Track(RenderFrame({jumps}, f, 2, 0))[0];
    ASSERT_EQ(marker.state, TrackState::kTracked) << "frame " << f;
    EXPECT_LT((marker.position_px - jumps(f)).norm(), 0.05) << "frame " << f;
    EXPECT_EQ(marker.identity_sure, f < 10) << "frame " << f;
  }
}

// Two markers given on one blob start merged, shown where they were given (the naming frame
// sends them there); the next Track carries them on the blob.
TEST(MarkerTracker, MarkersGivenOnOneBlobStartMergedAtTheirGivenPositions) {
  // b was given 3.2 px below its disc (a click off by that much), past the blob's box.
  const Eigen::Vector2d a(200.4, 150.2), b_drawn(201.4, 151.2), b(201.4, 154.4);
  const std::vector<Path> paths = {[&](int) { return a; }, [&](int) { return b_drawn; }};
  MarkerTracker tracker({}, 8);
  const auto& markers = tracker.Initialize(RenderFrame(paths, 0, 2, 0), {{"a", a}, {"b", b}}, 3.0);
  ASSERT_EQ(markers.size(), 2u);
  EXPECT_TRUE(tracker.just_initialized());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(markers[i].state, TrackState::kMerged) << i;
    EXPECT_TRUE(markers[i].identity_sure) << i;
    EXPECT_LT((markers[i].position_px - (i == 0 ? a : b)).norm(), 1e-9) << i;
  }
  tracker.Track(RenderFrame(paths, 1, 2, 0));
  EXPECT_FALSE(tracker.just_initialized());
  EXPECT_EQ(tracker.markers()[0].state, TrackState::kMerged);
}

// A marker hidden when initialized takes no other marker's blob that passes near its given
// position later; it is taken when it shows up where it was given.
TEST(MarkerTracker, MarkerHiddenAtInitTakesOnlyItsOwnBlob) {
  const Eigen::Vector2d given(200.4, 150.2);
  const Path hidden_then_back = [&](int f) {
    return f < 9 ? Eigen::Vector2d(kHidden, 0) : given + Eigen::Vector2d(0.5, 0.3);
  };
  // A marker nobody tracks (hidden at init too) walking past, 6.5 px away at its closest (frame
  // 6): its disc (radius 2 px) stays out of the init radius, 3 px.
  const Path passer = [](int f) { return Eigen::Vector2d(185.4 + 2.5 * f, 156.7); };
  // (Searched for max_coast_frames = 10 frames after the init.)
  const std::vector<Path> paths = {hidden_then_back, passer};
  MarkerTracker tracker({}, 8);
  tracker.Initialize(RenderFrame(paths, 0, 2, 0), {{"hidden", given}}, 3.0);
  EXPECT_EQ(tracker.markers()[0].state, TrackState::kMissing);
  for (int f = 1; f < 9; ++f) {
    const auto& markers = tracker.Track(RenderFrame(paths, f, 2, 0));
    EXPECT_NE(markers[0].state, TrackState::kTracked) << "frame " << f;
  }
  const auto& markers = tracker.Track(RenderFrame(paths, 9, 2, 0));
  EXPECT_EQ(markers[0].state, TrackState::kTracked);
  EXPECT_LT((markers[0].position_px - hidden_then_back(9)).norm(), 0.05);
}

TEST(MarkerTracker, InitializeTakesTheNearestBlobAndReportsUnmatched) {
  const std::vector<Path> paths = {[](int) { return Eigen::Vector2d(100, 100); },
                                   [](int) { return Eigen::Vector2d(130, 100); }};
  MarkerTracker tracker({}, 8);
  const auto& markers =
      tracker.Initialize(RenderFrame(paths, 0, 3, 0),
                         {{"left", {104, 97}}, {"right", {127, 103}}, {"nowhere", {400, 400}}});
  ASSERT_EQ(markers.size(), 3u);
  EXPECT_EQ(markers[0].state, TrackState::kTracked);
  EXPECT_LT((markers[0].position_px - Eigen::Vector2d(100, 100)).norm(), 0.05);
  EXPECT_LT((markers[1].position_px - Eigen::Vector2d(130, 100)).norm(), 0.05);
  EXPECT_EQ(markers[2].state, TrackState::kMissing);
  EXPECT_TRUE(tracker.unclaimed_blobs().empty());
  MarkerTracker all({}, 8);
  EXPECT_EQ(all.InitializeFromAllBlobs(RenderFrame(paths, 0, 3, 0)).size(), 2u);
}

}  // namespace
}  // namespace mocap
