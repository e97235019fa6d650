#include "studio/evaluation.h"

#include <gtest/gtest.h>

#include "studio/report.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap::studio {
namespace {

std::vector<NamedCamera> Rig() {
  std::vector<NamedCamera> rig;
  for (int i = 0; i < 4; ++i) {
    const double a = 2 * M_PI * i / 4;
    rig.push_back({"cam" + std::to_string(i),
                   testing::LookAtCamera({6 * std::cos(a), 6 * std::sin(a), 2}, {0, 0, 1})});
  }
  return rig;
}

// Two markers (mm, Z up) crossing paths over 20 frames.
MarkerTake Truth() {
  MarkerTake take;
  take.marker_names = {"A", "B"};
  take.frame_rate_hz = 100;
  take.first_frame = 235;  // as CMU 07_01: the result is numbered from 1 all the same
  for (int f = 0; f < 20; ++f)
    take.positions.push_back({{-200.0 + 20 * f, 0, 1000}, {200.0 - 20 * f, 300, 1000}});
  return take;
}

// Truth() with B moved to A + offset_mm in every frame.
MarkerTake TruthWithBAt(const Eigen::Vector3d& offset_mm) {
  MarkerTake take = Truth();
  for (auto& frame : take.positions) frame[1] = frame[0] + offset_mm;
  return take;
}

// The evaluation of a perfect result of `truth` but for B, missing in frame 5.
Evaluation EvaluateWithBLostInFrame5(const MarkerTake& truth) {
  MarkerTake result = truth;
  result.first_frame = 1;
  result.positions[5][1] = MarkerTake::Missing();
  return EvaluateTake(truth, result, Rig(), {});
}

TEST(EvaluateTake, PerfectResult) {
  const MarkerTake truth = Truth();
  MarkerTake result = truth;
  result.first_frame = 1;
  const Evaluation ev = EvaluateTake(truth, result, Rig(), {});
  EXPECT_EQ(ev.truth_frames, 20);
  EXPECT_EQ(ev.result_frames_matched, 20);
  EXPECT_EQ(ev.samples, 40);
  EXPECT_EQ(ev.observable, 40);
  EXPECT_NEAR(ev.rms_mm, 0, 1e-9);
  EXPECT_LT(ev.ideal_rms_mm, 1e-6);
  EXPECT_EQ(ev.lost, 0);
  EXPECT_EQ(ev.observable_apart, 40);
  EXPECT_EQ(ev.identity_swaps, 0);
  EXPECT_EQ(ev.nearest_truth_swaps, 0);
}

TEST(EvaluateTake, CountsErrorLostAndSwaps) {
  const MarkerTake truth = Truth();
  MarkerTake result = truth;
  result.first_frame = 1;
  result.positions[3][0].x() += 2.0;               // 2 mm error
  result.positions[5][1] = MarkerTake::Missing();  // lost
  for (int f = 10; f < 13; ++f) std::swap(result.positions[f][0], result.positions[f][1]);
  const Evaluation ev = EvaluateTake(truth, result, Rig(), {});
  EXPECT_EQ(ev.lost, 1);
  EXPECT_EQ(ev.identity_swaps, 2);  // each marker's run of mislabelled frames starts once
  EXPECT_EQ(ev.mislabelled_samples, 6);
  EXPECT_GT(ev.max_mm, 2.0);
}

// B 10 mm from A: one blob in every camera, so never seen apart, and its loss is counted in the
// first count only.
TEST(EvaluateTake, LostWhileMergedEverywhereIsNotLostApart) {
  const Evaluation ev = EvaluateWithBLostInFrame5(TruthWithBAt({10, 0, 0}));
  EXPECT_EQ(ev.observable, 40);
  EXPECT_EQ(ev.observable_apart, 0);
  EXPECT_EQ(ev.lost, 1);
  EXPECT_EQ(ev.lost_apart, 0);
}

// B 100 mm from A along x: cam0 and cam2 (on the x axis) see them on nearly one ray, one blob;
// cam1 and cam3 see them 8 px apart. Two cameras apart: seen apart, and lost apart when lost.
TEST(EvaluateTake, TwoCamerasApartMakeItObservableApart) {
  const Evaluation ev = EvaluateWithBLostInFrame5(TruthWithBAt({100, 0, 0}));
  EXPECT_EQ(ev.observable_apart, 40);
  EXPECT_EQ(ev.lost_apart, 1);
  EXPECT_EQ(ev.per_marker[1].lost_apart, 1);
  ASSERT_EQ(ev.lost_samples.size(), 1u);
  EXPECT_EQ(ev.lost_samples[0].frame, 5);
  EXPECT_EQ(ev.lost_samples[0].marker, 1);
  EXPECT_EQ(ev.lost_samples[0].cameras_drawn, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(ev.lost_samples[0].cameras_apart, (std::vector<int>{1, 3}));
  EXPECT_EQ(
      LostSamplesCsv(ev, {"cam0", "cam1", "cam2", "cam3"}),
      "frame,marker,cameras_drawn,cameras_apart,ambiguous\n5,B,cam0 cam1 cam2 cam3,cam1 cam3,0\n");
}

// B where the result has it but fewer than 2 cameras drew it: in frame 5 behind cam0, in front
// of cam2 only (13 m away on its axis; 49 degrees off cam1's and cam3's): invented, on its truth
// all the same; in frame 6 absent from the truth: invented, with no error to give.
TEST(EvaluateTake, APointWhereFewerThanTwoCamerasDrewTheMarkerIsInvented) {
  MarkerTake truth = Truth();
  truth.positions[5][1] = {7000, 0, 2000};
  MarkerTake result = truth;
  result.first_frame = 1;
  truth.positions[6][1] = MarkerTake::Missing();
  const Evaluation ev = EvaluateTake(truth, result, Rig(), {});
  EXPECT_EQ(ev.invented, 2);
  ASSERT_EQ(ev.invented_samples.size(), 2u);
  EXPECT_EQ(ev.invented_samples[0].frame, 5);
  EXPECT_EQ(ev.invented_samples[0].marker, 1);
  EXPECT_EQ(ev.invented_samples[0].cameras_drawn, (std::vector<int>{2}));
  EXPECT_NEAR(ev.invented_samples[0].error_mm, 0, 1e-9);
  EXPECT_EQ(ev.invented_samples[1].frame, 6);
  EXPECT_TRUE(ev.invented_samples[1].cameras_drawn.empty());
  EXPECT_EQ(ev.invented_samples[1].error_mm, -1);
  EXPECT_EQ(ev.lost, 0);
}

// With half the markers hidden at random (the same draws whatever B's position), A or B is
// drawn by fewer than 2 cameras in some frames. Where the truth has B 10 mm from A (a recording
// glitch: impossible for 25 mm markers), a sample whose partner >= 2 cameras drew is on the
// partner's blobs: listed, overlapping it, but not counted as invented; 100 mm apart, every
// such sample is invented.
Evaluation EvaluateHalfHiddenWithBAt(const Eigen::Vector3d& offset_mm) {
  const MarkerTake truth = TruthWithBAt(offset_mm);
  MarkerTake result = truth;
  result.first_frame = 1;
  EvaluationOptions options;
  options.view.dropout = 0.5;
  const Evaluation ev = EvaluateTake(truth, result, Rig(), options);
  int listed_overlapping = 0;
  for (const InventedSample& s : ev.invented_samples) {
    listed_overlapping += s.overlapping >= 0;
    if (s.overlapping >= 0) {
      EXPECT_EQ(s.overlapping, 1 - s.marker);
    }
  }
  EXPECT_EQ(listed_overlapping, ev.invented_overlapping);
  EXPECT_EQ(static_cast<int>(ev.invented_samples.size()),
            ev.invented + ev.invented_overlapping + ev.invented_coincident);
  return ev;
}

TEST(EvaluateTake, ASampleWhereTheTruthOverlapsADrawnMarkerIsNotInvented) {
  const Evaluation overlapping = EvaluateHalfHiddenWithBAt({10, 0, 0});
  const Evaluation apart = EvaluateHalfHiddenWithBAt({100, 0, 0});
  EXPECT_GT(overlapping.invented_overlapping, 0);
  EXPECT_EQ(apart.invented_overlapping, 0);
  EXPECT_GT(apart.invented, overlapping.invented);
  EXPECT_EQ(
      overlapping.invented + overlapping.invented_overlapping + overlapping.invented_coincident,
      apart.invented + apart.invented_coincident);
}

// B 300 mm behind A on cam0's ray through A (`on_ray`), or as far beside it: in cam0 they are
// one blob when both are drawn, and where either is hidden (half the markers are, at random)
// the other's blob is exactly where it would be.
MarkerTake TruthWithBBehindAInCam0(bool on_ray) {
  MarkerTake take = Truth();
  const Eigen::Vector3d cam0_mm(6000, 0, 2000);
  for (auto& frame : take.positions) {
    const Eigen::Vector3d ray = (frame[0] - cam0_mm).normalized();
    const Eigen::Vector3d beside = ray.cross(Eigen::Vector3d::UnitZ()).normalized();
    frame[1] = frame[0] + 300 * (on_ray ? ray : beside);
  }
  return take;
}

EvaluationOptions HalfHidden() {
  EvaluationOptions options;
  options.view.dropout = 0.5;
  return options;
}

// A sample one camera drew, where cam0 shows the other marker's blob at its place: the images
// are those of a marker seen by 2 cameras. Listed as coincident, not counted as invented.
TEST(EvaluateTake, ASampleOnAnotherMarkersBlobAtItsPlaceIsNotInvented) {
  for (const bool on_ray : {true, false}) {
    const MarkerTake truth = TruthWithBBehindAInCam0(on_ray);
    MarkerTake result = truth;
    result.first_frame = 1;
    const Evaluation ev = EvaluateTake(truth, result, Rig(), HalfHidden());
    int coincident = 0;
    for (const InventedSample& s : ev.invented_samples) {
      if (!s.coincident) continue;
      ++coincident;
      EXPECT_EQ(s.cameras_drawn.size(), 1u);  // and hidden in cam0, where the other is drawn
      EXPECT_NE(s.cameras_drawn[0], 0);
      EXPECT_LT(s.error_mm, 1e-6);
    }
    EXPECT_EQ(coincident, ev.invented_coincident);
    if (on_ray) {
      EXPECT_GT(ev.invented_coincident, 0);
    } else {
      EXPECT_EQ(ev.invented_coincident, 0);
      EXPECT_GT(ev.invented, 0);
    }
  }
}

// A lost everywhere: where it was seen apart by exactly 2 cameras, one of them cam0 with B
// hidden there, cam0's blob is B's place as much as A's: ambiguous, still counted lost apart.
TEST(EvaluateTake, ALostSampleSeenApartWhereAHiddenMarkerWouldBeOnItsBlobIsAmbiguous) {
  for (const bool on_ray : {true, false}) {
    const MarkerTake truth = TruthWithBBehindAInCam0(on_ray);
    MarkerTake result = truth;
    result.first_frame = 1;
    for (auto& frame : result.positions) frame[0] = MarkerTake::Missing();
    const Evaluation ev = EvaluateTake(truth, result, Rig(), HalfHidden());
    int ambiguous = 0;
    for (const LostSample& s : ev.lost_samples) {
      if (!s.ambiguous) continue;
      ++ambiguous;
      EXPECT_EQ(s.marker, 0);
      EXPECT_EQ(s.cameras_apart.size(), 2u);
      EXPECT_EQ(s.cameras_apart[0], 0);
    }
    EXPECT_EQ(ambiguous, ev.lost_apart_ambiguous);
    EXPECT_GT(ev.lost_apart, ev.lost_apart_ambiguous);
    if (on_ray) {
      EXPECT_GT(ev.lost_apart_ambiguous, 0);
    } else {
      EXPECT_EQ(ev.lost_apart_ambiguous, 0);
    }
  }
}

// The truth's B within 10 mm of A (a recording glitch: impossible for 25 mm markers); our A 7 mm
// from its truth, 3 mm from B's: nearer B's, but on its own marker: not a swap (strictly, one).
// Our A 20 mm off, past B: its truth overlaps B's, so which is which cannot be judged: not a
// swap either (strictly, one more).
TEST(EvaluateTake, ASampleOnItsOwnMarkerIsNotASwap) {
  const MarkerTake truth = TruthWithBAt({10, 0, 0});
  MarkerTake result = truth;
  result.first_frame = 1;
  result.positions[4][0].x() += 7.0;
  result.positions[8][0].x() += 20.0;
  const Evaluation ev = EvaluateTake(truth, result, Rig(), {});
  EXPECT_EQ(ev.identity_swaps, 0);
  EXPECT_EQ(ev.mislabelled_samples, 0);
  EXPECT_EQ(ev.nearest_truth_swaps, 2);
}

// B 40 mm from A (apart: more than the 25 mm diameter); our A 30 mm off, 10 mm from B: a swap.
TEST(EvaluateTake, ASampleOnAnotherMarkerApartIsASwap) {
  const MarkerTake truth = TruthWithBAt({40, 0, 0});
  MarkerTake result = truth;
  result.first_frame = 1;
  result.positions[8][0].x() += 30.0;
  const Evaluation ev = EvaluateTake(truth, result, Rig(), {});
  EXPECT_EQ(ev.identity_swaps, 1);
  EXPECT_EQ(ev.mislabelled_samples, 1);
  EXPECT_EQ(ev.nearest_truth_swaps, 1);
}

// B 28 mm from A along y (more than a diameter, but one blob with A in every camera): our A 16
// mm off towards B, 12 mm from B's truth, is a biased measurement on their shared blobs, not a
// swap; 27 mm off (beyond a diameter from its own truth) it is one.
TEST(EvaluateTake, ASampleWithinADiameterOnBlobsSharedEverywhereIsNotASwap) {
  const MarkerTake truth = TruthWithBAt({0, 28, 0});
  for (const double off_mm : {16.0, 27.0}) {
    MarkerTake result = truth;
    result.first_frame = 1;
    result.positions[8][0].y() += off_mm;
    const Evaluation ev = EvaluateTake(truth, result, Rig(), {});
    EXPECT_EQ(ev.observable_apart, 0);  // merged in every camera
    EXPECT_EQ(ev.nearest_truth_swaps, 1);
    if (off_mm < 25) {
      EXPECT_EQ(ev.identity_swaps, 0);
      EXPECT_EQ(ev.mislabelled_samples, 0);
      EXPECT_EQ(ev.nearer_another_on_shared_blobs, 1);
    } else {
      EXPECT_EQ(ev.identity_swaps, 1);
      EXPECT_EQ(ev.nearer_another_on_shared_blobs, 0);
    }
  }
}

TEST(EvaluateTake, ResultInMetresWithOffsetFrameNumbers) {
  const MarkerTake truth = Truth();
  MarkerTake result = truth;
  result.units = LengthUnit::kMetre;
  for (auto& frame : result.positions)
    for (auto& p : frame) p /= 1000;
  result.positions.erase(result.positions.begin(), result.positions.begin() + 5);
  result.first_frame = 6;
  const Evaluation ev = EvaluateTake(truth, result, Rig(), {});
  EXPECT_EQ(ev.result_frames_matched, 15);
  EXPECT_EQ(ev.lost, 10);
  EXPECT_NEAR(ev.rms_mm, 0, 1e-9);
}

TEST(EvaluateTake, IdealBaselineGrowsWithNoise) {
  EvaluationOptions options;
  options.view.noise_px = 0.5;
  MarkerTake result = Truth();
  result.first_frame = 1;
  const Evaluation ev = EvaluateTake(Truth(), result, Rig(), options);
  EXPECT_GT(ev.ideal_rms_mm, 1.0);
  EXPECT_LT(ev.ideal_rms_mm, 20.0);
}

}  // namespace
}  // namespace mocap::studio
