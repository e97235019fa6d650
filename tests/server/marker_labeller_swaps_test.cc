// MarkerLabeller::ExchangeSwapped: two neighbours measured on each other's blobs are given back
// their own, judged by the distances to the markers they moved rigidly with. A foot as in the
// CMU walk (metres): heel, toe 220 mm ahead, fifth metatarsal 195 mm ahead and 55 mm aside,
// ankle above the heel, walking along +X at 1.2 m/s (120 Hz).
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

}  // namespace
}  // namespace mocap
