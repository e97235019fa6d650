// MarkerLabeller::ExchangeSwapped: two neighbours measured on each other's blobs are given back
// their own, judged by the distances to the markers they moved rigidly with. A foot as in the
// CMU walk (metres): heel, toe 220 mm ahead, fifth metatarsal 195 mm ahead and 55 mm aside,
// ankle above the heel, walking along +X at 1.2 m/s (120 Hz).
// MarkerLabeller::ExchangeMirroredTwins: two such feet, left and right, mirror images; the
// left's toe and fifth metatarsal judged by the right's bones.
#include <gtest/gtest.h>

#include "server/reconstruction/marker_labeller.h"

namespace mocap {
namespace {

constexpr int kHeel = 0, kToe = 1, kMt5 = 2, kAnkle = 3;

std::vector<Eigen::Vector3d> Foot(int g, double mt5_ahead_m = 0.19) {
  const Eigen::Vector3d heel(-0.5 + 0.01 * g, 0, 0.05);
  return {heel, heel + Eigen::Vector3d(0.22, 0, -0.02),
          heel + Eigen::Vector3d(mt5_ahead_m, 0.055, -0.02), heel + Eigen::Vector3d(0.02, 0, 0.08)};
}

Frame3D Measured(int g, const std::vector<Eigen::Vector3d>& markers) {
  Frame3D frame;
  frame.sequence = static_cast<uint64_t>(g);
  for (const Eigen::Vector3d& x : markers) {
    Marker3D marker;
    marker.position_m = x;
    marker.camera_slots = {0, 1, 2};
    frame.markers.push_back(marker);
  }
  return frame;
}

// A labeller that followed the foot for 40 groups (every distance learnt as rigid), then the
// measurement of group 40 with toe and fifth metatarsal exchanged: how many pairs it gives back,
// and the result.
struct Outcome {
  int exchanged = 0;
  Frame3D frame;
};
Outcome ExchangeAfterLearning(const MarkerLabellerOptions& options, bool swapped,
                              double mt5_ahead_m = 0.19) {
  MarkerLabeller labeller(options);
  for (int g = 0; g < 40; ++g) labeller.Update(Measured(g, Foot(g, mt5_ahead_m)));
  std::vector<Eigen::Vector3d> markers = Foot(40, mt5_ahead_m);
  if (swapped) std::swap(markers[kToe], markers[kMt5]);
  Outcome out{0, Measured(40, markers)};
  out.exchanged = labeller.ExchangeSwapped(&out.frame);
  return out;
}

TEST(ExchangeSwapped, TwoNeighboursOnEachOthersBlobsGetTheirOwnBack) {
  const Outcome out = ExchangeAfterLearning({}, /*swapped=*/true);
  EXPECT_EQ(out.exchanged, 1);
  for (int m : {kHeel, kToe, kMt5, kAnkle}) {
    ASSERT_TRUE(out.frame.markers[m].position_m) << m;
    EXPECT_LT((*out.frame.markers[m].position_m - Foot(40)[m]).norm(), 1e-9) << m;
  }
}

TEST(ExchangeSwapped, MarkersOnTheirOwnBlobsStayThere) {
  const Outcome out = ExchangeAfterLearning({}, /*swapped=*/false);
  EXPECT_EQ(out.exchanged, 0);
  EXPECT_LT((*out.frame.markers[kToe].position_m - Foot(40)[kToe]).norm(), 1e-9);
}

TEST(ExchangeSwapped, NotWhenTheirPartnersCannotTellThemApart) {
  // The fifth metatarsal as far from the heel and ankle as the toe is, but for 0.5 and 1 mm:
  // exchanged, each fits its partners less than swap_min_gain_m better.
  const Outcome out = ExchangeAfterLearning({}, /*swapped=*/true, /*mt5_ahead_m=*/0.2135);
  EXPECT_EQ(out.exchanged, 0);
}

TEST(ExchangeSwapped, NotWhenOff) {
  MarkerLabellerOptions off;
  off.swap_min_gain_m = 0;
  EXPECT_EQ(ExchangeAfterLearning(off, /*swapped=*/true).exchanged, 0);
}

// Left foot (markers 0-3) at y = +0.15 m, right foot (4-7) its mirror image at y = -0.15 m.
constexpr int kRight = 4;
std::vector<Eigen::Vector3d> Feet(int g) {
  std::vector<Eigen::Vector3d> feet;
  for (const double side : {1.0, -1.0}) {
    for (Eigen::Vector3d x : Foot(g)) {
      x.y() = side * (x.y() + 0.15);
      feet.push_back(x);
    }
  }
  return feet;
}

MarkerLabeller FeetLabeller(const MarkerLabellerOptions& options = {}) {
  MarkerLabeller labeller(options);
  std::vector<Bone> bones;
  for (const int side : {0, kRight})
    for (const auto& [from, to] :
         {std::pair{kHeel, kToe}, {kHeel, kMt5}, {kToe, kMt5}, {kHeel, kAnkle}})
      bones.push_back({side + from, side + to});
  labeller.SetBones(bones);
  labeller.SetMirrors({4, 5, 6, 7, 0, 1, 2, 3});
  return labeller;
}

// Feet(g), the left foot's toe and fifth metatarsal exchanged when `exchanged`, the left foot
// missing unless `left`.
Frame3D FeetMeasured(int g, bool exchanged, bool left = true) {
  std::vector<Eigen::Vector3d> feet = Feet(g);
  if (exchanged) std::swap(feet[kToe], feet[kMt5]);
  Frame3D frame = Measured(g, feet);
  if (!left)
    for (int m = 0; m < kRight; ++m) frame.markers[m].position_m.reset();
  return frame;
}

// From group `from` on, measurements with the left toe and fifth metatarsal exchanged, given
// to ExchangeMirroredTwins then Update: the group each exchange was made in.
std::vector<int> ExchangesOfExchangedFrom(MarkerLabeller* labeller, int from, int to) {
  std::vector<int> groups;
  for (int g = from; g < to; ++g) {
    Frame3D frame = FeetMeasured(g, /*exchanged=*/true);
    if (labeller->ExchangeMirroredTwins(&frame) > 0) {
      groups.push_back(g);
      for (int m = 0; m < 2 * kRight; ++m) {
        EXPECT_LT((*frame.markers[m].position_m - Feet(g)[m]).norm(), 1e-9) << m << " at " << g;
      }
    }
    labeller->Update(frame);
  }
  return groups;
}

TEST(ExchangeMirroredTwins, TwinsNamedOnEachOthersBlobsAreExchangedAfterTheGroupsInARow) {
  // The right foot is followed for 40 groups; the left one is named from group 40 on, its toe
  // and fifth metatarsal on each other's blobs.
  MarkerLabeller labeller = FeetLabeller();
  for (int g = 0; g < 40; ++g) labeller.Update(FeetMeasured(g, false, /*left=*/false));
  EXPECT_EQ(ExchangesOfExchangedFrom(&labeller, 40, 40 + MarkerLabellerOptions{}.twin_swap_groups),
            std::vector<int>{39 + MarkerLabellerOptions{}.twin_swap_groups});
  // The tracks follow the exchanged measurements: the next group's true blobs are predicted
  // there (once a group is labelled: until then the exchanged tracks are new segments).
  const int next = 40 + MarkerLabellerOptions{}.twin_swap_groups;
  Group group;
  group.sequence = next;
  labeller.Relabel(&group, {}, 2 * kRight);
  const auto predicted = labeller.Predictions(next, 2 * kRight);
  for (int m : {kToe, kMt5}) {
    ASSERT_TRUE(predicted[m]) << m;
    EXPECT_LT((*predicted[m] - Feet(next)[m]).norm(), 0.005) << m;
  }
}

TEST(ExchangeMirroredTwins, TwinsOnTheirOwnBlobsStayThere) {
  MarkerLabeller labeller = FeetLabeller();
  for (int g = 0; g < 40; ++g) labeller.Update(FeetMeasured(g, false, /*left=*/false));
  for (int g = 40; g < 50; ++g) {
    Frame3D frame = FeetMeasured(g, /*exchanged=*/false);
    EXPECT_EQ(labeller.ExchangeMirroredTwins(&frame), 0) << g;
    labeller.Update(frame);
  }
}

TEST(ExchangeMirroredTwins, ASideLearntRightThatChangesIsExchanged) {
  MarkerLabeller labeller = FeetLabeller();
  for (int g = 0; g < 40; ++g) labeller.Update(FeetMeasured(g, false));
  const int groups = MarkerLabellerOptions{}.twin_swap_groups;
  EXPECT_EQ(ExchangesOfExchangedFrom(&labeller, 40, 40 + groups), std::vector<int>{39 + groups});
}

TEST(ExchangeMirroredTwins, NotWhenEitherSideCouldBeTheExchangedOne) {
  // Learnt with the left twins exchanged all along: each side looks exchanged to the other.
  MarkerLabeller labeller = FeetLabeller();
  for (int g = 0; g < 40; ++g) labeller.Update(FeetMeasured(g, /*exchanged=*/true));
  EXPECT_TRUE(ExchangesOfExchangedFrom(&labeller, 40, 50).empty());
}

TEST(ExchangeMirroredTwins, NotWhenTheImagesBonesAreNotKnown) {
  MarkerLabeller labeller = FeetLabeller();
  const int few = MarkerLabellerOptions{}.rigid_min_frames - 10;
  for (int g = 0; g < few; ++g) labeller.Update(FeetMeasured(g, false, /*left=*/false));
  EXPECT_TRUE(ExchangesOfExchangedFrom(&labeller, few, few + 5).empty());
}

TEST(ExchangeMirroredTwins, NotForTwinsFartherApartThanANeighbourSwap) {
  MarkerLabellerOptions near;
  near.swap_max_distance_m = 0.05;  // the toe and fifth metatarsal are 63 mm apart
  MarkerLabeller labeller = FeetLabeller(near);
  for (int g = 0; g < 40; ++g) labeller.Update(FeetMeasured(g, false, /*left=*/false));
  EXPECT_TRUE(ExchangesOfExchangedFrom(&labeller, 40, 50).empty());
}

TEST(ExchangeMirroredTwins, NotWhenOff) {
  MarkerLabellerOptions off;
  off.twin_swap_min_gain_m = 0;
  MarkerLabeller labeller = FeetLabeller(off);
  for (int g = 0; g < 40; ++g) labeller.Update(FeetMeasured(g, false, /*left=*/false));
  EXPECT_TRUE(ExchangesOfExchangedFrom(&labeller, 40, 50).empty());
}

}  // namespace
}  // namespace mocap
