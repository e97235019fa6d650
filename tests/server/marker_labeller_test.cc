// MarkerLabeller: labels carried from the 3D tracks to every camera's points, merged blobs
// refused, lost markers re-acquired under their own name from unlabelled points, impossible
// measurements dropped. Four cameras around a small set of moving markers (metres, Z up).
#include "server/reconstruction/marker_labeller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "server/reconstruction/group_triangulation.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

// Markers of one rigid body walking along +X at 1.2 m/s (120 Hz), at group `g`.
std::vector<Eigen::Vector3d> LabellerTestMarkers(int g) {
  const Eigen::Vector3d at(-0.5 + 0.01 * g, 0, 1);
  return {at + Eigen::Vector3d(0, 0, 0.3), at + Eigen::Vector3d(0.1, 0.05, 0),
          at + Eigen::Vector3d(-0.1, 0.05, 0), at + Eigen::Vector3d(0, -0.1, -0.2)};
}

class LabellerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cameras_ = testing::FourCamerasAroundTheOrigin();
    for (const auto& camera : cameras_) pointers_.push_back(camera.get());
  }

  static std::vector<Eigen::Vector3d> Markers(int g) { return LabellerTestMarkers(g); }

  // One view per camera with every marker's projection, labelled as the clients would.
  Group MakeGroup(int g, const std::vector<Eigen::Vector3d>& markers) const {
    Group group;
    group.sequence = static_cast<uint64_t>(g);
    for (int slot = 0; slot < static_cast<int>(pointers_.size()); ++slot) {
      View view;
      view.camera_slot = slot;
      view.frame.sequence = group.sequence;
      for (int m = 0; m < static_cast<int>(markers.size()); ++m) {
        const auto pixel = pointers_[slot]->ProjectToPixel(markers[m]);
        if (pixel) view.frame.points.push_back({m, pixel->x(), pixel->y(), 6.0f});
      }
      group.views.push_back(view);
    }
    return group;
  }

  // Relabel, triangulate, validate, update: the server pipeline's steps.
  Frame3D Step(Group group, int marker_count) {
    labeller_.Relabel(&group, pointers_, marker_count);
    last_labelled_ = group;
    Frame3D frame = TriangulateGroup(group, pointers_, marker_count);
    labeller_.Validate(&frame);
    labeller_.Update(frame);
    return frame;
  }

  // A labeller with `options` that has followed every marker for `groups` groups.
  void Learn(const MarkerLabellerOptions& options, int groups = 40) {
    labeller_ = MarkerLabeller(options);
    for (int g = 0; g < groups; ++g) Step(MakeGroup(g, Markers(g)), 4);
  }

  // A labeller with `options`, primed by a first pass over 40 groups (`primed`) or not, that
  // has followed markers 0-2 for groups 0-2 with marker 3 hidden from every camera.
  void StartWithMarker3Hidden(const MarkerLabellerOptions& options, bool primed) {
    Learn(options);
    const MarkerLabeller first = labeller_;
    labeller_ = MarkerLabeller(options);
    if (primed) labeller_.PrimeFrom(first);
    for (int g = 0; g < 3; ++g) {
      Group group = MakeGroup(g, Markers(g));
      for (View& view : group.views) view.frame.points.pop_back();
      Step(group, 4);
    }
  }

  // An unlabelled point where camera `slot` sees `x` (a lone marker's blob).
  void AddUnlabelled(Group* group, int slot, const Eigen::Vector3d& x) const {
    const auto pixel = pointers_[slot]->ProjectToPixel(x);
    group->views[slot].frame.points.push_back({protocol::kUnlabeled, pixel->x(), pixel->y(), 6});
  }

  // `group` with marker `marker`'s labelled points taken out (hidden from every camera).
  static Group WithoutMarker(Group group, int marker) {
    for (View& v : group.views) {
      auto& points = v.frame.points;
      points.erase(std::remove_if(points.begin(), points.end(),
                                  [&](const auto& p) { return p.marker_index == marker; }),
                   points.end());
    }
    return group;
  }

  static int LabelOfPointNear(const View& view, const Eigen::Vector2d& pixel) {
    for (const auto& p : view.frame.points)
      if ((Eigen::Vector2d(p.x, p.y) - pixel).norm() < 1e-6) return p.marker_index;
    return -2;
  }

  std::vector<std::unique_ptr<Camera>> cameras_;
  std::vector<const Camera*> pointers_;
  MarkerLabeller labeller_;
  Group last_labelled_;
};

TEST_F(LabellerTest, TracksCorrectAClientThatSwappedTwoLabels) {
  for (int g = 0; g < 10; ++g) Step(MakeGroup(g, Markers(g)), 4);
  Group group = MakeGroup(10, Markers(10));
  std::swap(group.views[1].frame.points[1].marker_index,
            group.views[1].frame.points[2].marker_index);
  const Frame3D frame = Step(group, 4);
  for (int m = 0; m < 4; ++m) {
    ASSERT_TRUE(frame.markers[m].position_m) << m;
    EXPECT_LT((*frame.markers[m].position_m - Markers(10)[m]).norm(), 1e-6) << m;
    EXPECT_EQ(frame.markers[m].camera_slots.size(), 4u) << m;
  }
}

// Markers(g) plus a fifth 2 cm behind marker 1 on camera 0's ray through it: one blob there.
std::vector<Eigen::Vector3d> WithHiddenPartner(int g, const Camera& camera0) {
  std::vector<Eigen::Vector3d> markers = LabellerTestMarkers(g);
  const Eigen::Vector3d ray = (markers[1] - camera0.CenterInWorld()).normalized();
  markers.push_back(markers[1] + 0.02 * ray);
  return markers;
}

TEST_F(LabellerTest, MergedBlobIsGivenToNeitherByPosition) {
  for (int g = 0; g < 10; ++g) Step(MakeGroup(g, WithHiddenPartner(g, *pointers_[0])), 5);
  Group group = MakeGroup(10, WithHiddenPartner(10, *pointers_[0]));
  auto& points = group.views[0].frame.points;  // camera 0: the two as one blob, usual area
  const Eigen::Vector2d merged(points[1].x, points[1].y);
  points[1].marker_index = protocol::kUnlabeled;
  points.pop_back();
  const Frame3D frame = Step(group, 5);
  EXPECT_EQ(LabelOfPointNear(last_labelled_.views[0], merged), protocol::kUnlabeled);
  for (int m : {1, 4}) {
    ASSERT_TRUE(frame.markers[m].position_m) << m;  // from the three other cameras
    EXPECT_EQ(frame.markers[m].camera_slots.size(), 3u) << m;
  }
}

// Markers(g) plus a fifth 2 cm behind marker 1 on camera 0's ray, 1.5 px beside it there.
std::vector<Eigen::Vector3d> WithNeighbourBeside(int g, const Camera& camera0) {
  std::vector<Eigen::Vector3d> markers = LabellerTestMarkers(g);
  const Eigen::Vector3d ray = (markers[1] - camera0.CenterInWorld()).normalized();
  const Eigen::Vector3d sideways = ray.cross(Eigen::Vector3d::UnitZ()).normalized();
  const double metres_per_px =
      (markers[1] - camera0.CenterInWorld()).norm() / camera0.intrinsics.fx;
  markers.push_back(markers[1] + 0.02 * ray + 1.5 * metres_per_px * sideways);
  return markers;
}

// Then the fifth is hidden from camera 0 (dropout): its prediction falls on marker 1's blob
// there, within the blob's radius, but 1.5 px farther than marker 1's, and the blob is one
// marker's size. Both there, it would be merged-sized with its centroid between them: it is
// marker 1's. With the margin off, it is nobody's.
class AloneOnABlobTest : public LabellerTest {
 protected:
  Frame3D HideTheFifthFromCamera0() {
    for (int g = 0; g < 10; ++g) Step(MakeGroup(g, WithNeighbourBeside(g, *pointers_[0])), 5);
    Group group = MakeGroup(10, WithNeighbourBeside(10, *pointers_[0]));
    auto& points = group.views[0].frame.points;
    blob_px_ = Eigen::Vector2d(points[1].x, points[1].y);
    EXPECT_NEAR((Eigen::Vector2d(points[4].x, points[4].y) - blob_px_).norm(), 1.5, 0.05);
    points.pop_back();
    return Step(group, 5);
  }
  Eigen::Vector2d blob_px_;
};

TEST_F(AloneOnABlobTest, AOneMarkerBlobIsTheNearerPredictionsWhenTheOtherIsHidden) {
  const Frame3D frame = HideTheFifthFromCamera0();
  EXPECT_EQ(LabelOfPointNear(last_labelled_.views[0], blob_px_), 1);
  ASSERT_TRUE(frame.markers[1].position_m);
  EXPECT_EQ(frame.markers[1].camera_slots.size(), 4u);
  EXPECT_LT((*frame.markers[1].position_m - WithNeighbourBeside(10, *pointers_[0])[1]).norm(),
            1e-6);
}

TEST_F(AloneOnABlobTest, WithoutTheMarginItIsNobodys) {
  MarkerLabellerOptions options;
  options.alone_margin_px = 0;
  labeller_ = MarkerLabeller(options);
  const Frame3D frame = HideTheFifthFromCamera0();
  EXPECT_EQ(LabelOfPointNear(last_labelled_.views[0], blob_px_), protocol::kUnlabeled);
  ASSERT_TRUE(frame.markers[1].position_m);
  EXPECT_EQ(frame.markers[1].camera_slots.size(), 3u);
}

TEST_F(LabellerTest, MergedBlobIsGivenToNeitherByArea) {
  for (int g = 0; g < 20; ++g) Step(MakeGroup(g, Markers(g)), 4);
  Group group = MakeGroup(20, Markers(20));
  auto& points = group.views[0].frame.points;  // camera 0: marker 1 with a 4x blob
  const Eigen::Vector2d at(points[1].x, points[1].y);
  points[1].area_px = 24;
  const Frame3D frame = Step(group, 4);
  EXPECT_EQ(LabelOfPointNear(last_labelled_.views[0], at), protocol::kUnlabeled);
  ASSERT_TRUE(frame.markers[1].position_m);
  EXPECT_EQ(frame.markers[1].camera_slots.size(), 3u);
}

// Blobs as a thresholded 14 mm marker makes them: pi (r + 0.5)^2 px for a disc of radius r px.
void SetBlobAreas(const std::vector<const Camera*>& cameras,
                  const std::vector<Eigen::Vector3d>& markers, Group* group) {
  for (View& view : group->views) {
    const Camera& camera = *cameras[view.camera_slot];
    for (auto& p : view.frame.points) {
      const double r_px =
          0.007 * camera.intrinsics.fx / camera.PointInCam(markers[p.marker_index]).z();
      p.area_px = static_cast<float>(M_PI * (r_px + 0.5) * (r_px + 0.5));
    }
  }
}

TEST_F(LabellerTest, AMergedBlobIsToldByItsAreaNearAndFar) {
  // 1.5 m along +X: 2.5 m from camera 0 (a 1.4 px disc, an 11 px blob), 5.5 m from camera 2
  // (0.64 px, 4 px). Blob areas do not scale with the square of the distance; taken as if they
  // did, the size learnt from all four cameras let camera 0's merged blob (1.7 times a lone
  // one, as two markers 1 px apart make it) pass for a lone one.
  const auto markers = [](int g) {
    std::vector<Eigen::Vector3d> at = LabellerTestMarkers(g);
    for (auto& x : at) x += Eigen::Vector3d(2.0, 0, 0);
    return at;
  };
  for (int g = 0; g < 20; ++g) {
    Group group = MakeGroup(g, markers(g));
    SetBlobAreas(pointers_, markers(g), &group);
    const Frame3D frame = Step(group, 4);
    if (g < 10) continue;  // sizes learnt
    for (int m = 0; m < 4; ++m)
      EXPECT_EQ(frame.markers[m].camera_slots.size(), 4u) << "lone blobs, group " << g;
  }
  for (int slot : {0, 2}) {
    Group group = MakeGroup(20 + slot, markers(20 + slot));
    SetBlobAreas(pointers_, markers(20 + slot), &group);
    auto& point = group.views[slot].frame.points[1];
    point.area_px *= 1.7f;  // marker 1 merged with a neighbour 1 px off, hidden elsewhere
    const Eigen::Vector2d at(point.x, point.y);
    const Frame3D frame = Step(group, 4);
    EXPECT_EQ(LabelOfPointNear(last_labelled_.views[slot], at), protocol::kUnlabeled) << slot;
    EXPECT_EQ(frame.markers[1].camera_slots.size(), 3u) << slot;
  }
}

TEST_F(LabellerTest, LostMarkerIsReacquiredUnderItsNameFromUnlabelledPoints) {
  for (int g = 0; g < 40; ++g) Step(MakeGroup(g, Markers(g)), 4);
  // Marker 3 is hidden for 8 groups, then comes back unlabelled in every camera.
  for (int g = 40; g < 48; ++g) {
    Group group = MakeGroup(g, Markers(g));
    for (View& v : group.views) v.frame.points.pop_back();
    const Frame3D frame = Step(group, 4);
    EXPECT_FALSE(frame.markers[3].position_m) << "never a stale point, group " << g;
  }
  Group group = MakeGroup(48, Markers(48));
  for (View& v : group.views) v.frame.points.back().marker_index = protocol::kUnlabeled;
  const Frame3D frame = Step(group, 4);
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_LT((*frame.markers[3].position_m - Markers(48)[3]).norm(), 1e-6);
}

TEST_F(LabellerTest, ASegmentLastsWhileTheTrackFollowsTheMarkerAndChangesWhenItStartsAgain) {
  EXPECT_EQ(labeller_.Segment(3), 0u);
  for (int g = 0; g < 40; ++g) Step(MakeGroup(g, Markers(g)), 4);
  const uint32_t first = labeller_.Segment(3);
  EXPECT_NE(first, 0u);
  // Hidden for 3 groups: it coasts, the same track.
  for (int g = 40; g < 43; ++g) {
    Group group = MakeGroup(g, Markers(g));
    for (View& v : group.views) v.frame.points.pop_back();
    Step(group, 4);
  }
  Step(MakeGroup(43, Markers(43)), 4);
  EXPECT_EQ(labeller_.Segment(3), first);
  // Hidden for 8: lost, found again from unlabelled points: a new track.
  for (int g = 44; g < 52; ++g) {
    Group group = MakeGroup(g, Markers(g));
    for (View& v : group.views) v.frame.points.pop_back();
    Step(group, 4);
  }
  Group group = MakeGroup(52, Markers(52));
  for (View& v : group.views) v.frame.points.back().marker_index = protocol::kUnlabeled;
  ASSERT_TRUE(Step(group, 4).markers[3].position_m);
  EXPECT_NE(labeller_.Segment(3), first);
  EXPECT_NE(labeller_.Segment(3), 0u);
  for (int m = 0; m < 3; ++m) EXPECT_NE(labeller_.Segment(m), labeller_.Segment(3)) << m;
}

// Marker 3 swings 3 cm up and down against the others (no rigid partner), then is 3 cm off
// its constant-velocity path in one group (a glitch): its prediction misses its blobs by more
// than the gate in every camera.
class StarvedTest : public LabellerTest {
 protected:
  static std::vector<Eigen::Vector3d> Swinging(int g) {
    std::vector<Eigen::Vector3d> markers = Markers(g);
    markers[3].z() += 0.03 * std::sin(0.3 * g);
    return markers;
  }
  Eigen::Vector3d Glitched() const { return Swinging(40)[3] + Eigen::Vector3d(0, 0, 0.03); }
  Frame3D Glitch() {
    for (int g = 0; g < 40; ++g) Step(MakeGroup(g, Swinging(g)), 4);
    std::vector<Eigen::Vector3d> markers = Swinging(40);
    markers[3] = Glitched();
    return Step(MakeGroup(40, markers), 4);
  }
};

TEST_F(StarvedTest, TracksThatClaimedNothingAreSearchedForLikeLostOnes) {
  const Frame3D frame = Glitch();
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_LT((*frame.markers[3].position_m - Glitched()).norm(), 1e-6);
}

// Seen by camera 0 only, marker 3 cannot be measured; searched for and not found elsewhere, it
// keeps the point it claimed there (nobody else gets it).
TEST_F(LabellerTest, AStarvedTrackFoundNowhereElseKeepsItsPoint) {
  for (int g = 0; g < 40; ++g) Step(MakeGroup(g, Markers(g)), 4);
  Group group = MakeGroup(40, Markers(40));
  for (size_t v = 1; v < group.views.size(); ++v) group.views[v].frame.points.pop_back();
  EXPECT_FALSE(Step(group, 4).markers[3].position_m);
  const auto pixel = pointers_[0]->ProjectToPixel(Markers(40)[3]);
  EXPECT_EQ(LabelOfPointNear(last_labelled_.views[0], *pixel), 3);
}

TEST_F(StarvedTest, WithoutTheSearchTheyCoast) {
  MarkerLabellerOptions options;
  options.search_starved = false;
  labeller_ = MarkerLabeller(options);
  const Frame3D frame = Glitch();
  EXPECT_FALSE(frame.markers[3].position_m);
  for (int m = 0; m < 3; ++m) EXPECT_TRUE(frame.markers[m].position_m) << m;
}

// Played backwards from where a forward labelling ended, the tracks keep the forward names,
// even when every client's labels of markers 1 and 2 are swapped (a 2D tracker's late swap).
TEST_F(LabellerTest, StartedReversedTheTracksKeepTheForwardNames) {
  for (int g = 0; g < 40; ++g) Step(MakeGroup(g, Markers(g)), 4);
  const auto swapped = [&](int g, uint64_t mirrored) {
    Group group = MakeGroup(g, Markers(g));
    group.sequence = mirrored;
    for (View& v : group.views)
      std::swap(v.frame.points[1].marker_index, v.frame.points[2].marker_index);
    return group;
  };
  const MarkerLabeller forward = labeller_;
  labeller_ = MarkerLabeller();
  labeller_.StartReversed(forward, 39);
  for (int g = 39; g > 30; --g) {
    const Frame3D frame = Step(swapped(g, static_cast<uint64_t>(39 - g)), 4);
    for (int m = 0; m < 4; ++m) {
      ASSERT_TRUE(frame.markers[m].position_m) << g << " " << m;
      EXPECT_LT((*frame.markers[m].position_m - Markers(g)[m]).norm(), 1e-6) << g << " " << m;
    }
  }
  // A track coasting at the forward end (hidden in its last 2 groups) starts where it was
  // predicted there and is followed on.
  labeller_ = MarkerLabeller();
  for (int g = 0; g < 40; ++g) {
    Group group = MakeGroup(g, Markers(g));
    if (g >= 38)
      for (View& v : group.views) v.frame.points.pop_back();
    Step(group, 4);
  }
  const MarkerLabeller coasting = labeller_;
  labeller_ = MarkerLabeller();
  labeller_.StartReversed(coasting, 39);
  const uint32_t started = labeller_.Segment(3);
  EXPECT_NE(started, 0u);
  for (int g = 39; g > 34; --g) {
    Group group = MakeGroup(g, Markers(g));
    group.sequence = static_cast<uint64_t>(39 - g);
    for (View& v : group.views) v.frame.points.back().marker_index = protocol::kUnlabeled;
    if (g >= 38)
      for (View& v : group.views) v.frame.points.pop_back();
    const Frame3D frame = Step(group, 4);
    if (g >= 38) continue;
    ASSERT_TRUE(frame.markers[3].position_m) << g;
    EXPECT_LT((*frame.markers[3].position_m - Markers(g)[3]).norm(), 1e-6) << g;
    EXPECT_EQ(labeller_.Segment(3), started) << g;  // the same track, not found anew
  }
  // Primed only (no tracks), the clients' labels decide.
  labeller_ = MarkerLabeller();
  labeller_.PrimeFrom(forward);
  const Frame3D frame = Step(swapped(39, 0), 4);
  ASSERT_TRUE(frame.markers[1].position_m);
  EXPECT_LT((*frame.markers[1].position_m - Markers(39)[2]).norm(), 1e-6);
}

// Marker 3 clean in camera 0 only; in cameras 1 and 2 its blobs are 1.5 times its usual area
// (a stray pixel, or a hidden neighbour), `offset_px` from where it is; hidden in camera 3.
class LargeBlobTest : public LabellerTest {
 protected:
  Frame3D Large(double offset_px, std::vector<int> large_slots = {1, 2}) {
    for (int g = 0; g < 40; ++g) Step(MakeGroup(g, Markers(g)), 4);
    Group group = MakeGroup(40, Markers(40));
    for (int slot : large_slots) {
      auto& p = group.views[slot].frame.points.back();
      p.area_px = 9;
      p.y += offset_px;
    }
    group.views[3].frame.points.pop_back();
    return Step(group, 4);
  }
};

TEST_F(LargeBlobTest, ATrackWithOneCleanViewTakesLargeBlobsRightOnItsPrediction) {
  const Frame3D frame = Large(0.1);
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_EQ(frame.markers[3].camera_slots.size(), 3u);
  EXPECT_LT((*frame.markers[3].position_m - Markers(40)[3]).norm(), 0.002);
}

TEST_F(LargeBlobTest, NotWhenTheyAreOffIt) {
  EXPECT_FALSE(Large(0.6).markers[3].position_m);  // half a neighbour's offset: merged
}

// Large in camera 0 too: every view may be other markers' merged blobs, on a prediction that
// may be wrong (CMU walk, wrong points: LBHD 66 mm off on two such blobs in the take's last
// frame, a swap).
TEST_F(LargeBlobTest, NorWhenNoViewIsClean) {
  EXPECT_FALSE(Large(0.1, {0, 1, 2}).markers[3].position_m);
}

// Marker 3 hidden for 8 groups, then back in camera 0 as a blob the client flags merged (two
// of its 2D tracks on it: its own and a neighbour's that lost its blob), of `area_px`, and in
// camera 1 unlabelled (area 6, the usual); hidden in the others.
class ClientMergedReacquireTest : public LabellerTest {
 protected:
  Frame3D Back(float area_px) {
    for (int g = 0; g < 40; ++g) Step(MakeGroup(g, Markers(g)), 4);
    for (int g = 40; g < 48; ++g) {
      Group group = MakeGroup(g, Markers(g));
      for (View& v : group.views) v.frame.points.pop_back();
      Step(group, 4);
    }
    Group group = MakeGroup(48, Markers(48));
    group.views[0].frame.points.back().marker_index = protocol::kMerged;
    group.views[0].frame.points.back().area_px = area_px;
    group.views[1].frame.points.back().marker_index = protocol::kUnlabeled;
    for (size_t v = 2; v < group.views.size(); ++v) group.views[v].frame.points.pop_back();
    return Step(group, 4);
  }
};

TEST_F(ClientMergedReacquireTest, ALoneLookingOneNoLiveMarkerIsOnHelpsFindALostMarker) {
  const Frame3D frame = Back(6);
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_LT((*frame.markers[3].position_m - Markers(48)[3]).norm(), 1e-6);
}

TEST_F(ClientMergedReacquireTest, OneLargerThanOneMarkerDoesNot) {
  EXPECT_FALSE(Back(9).markers[3].position_m);  // 1.5 times the usual area: two in it
}

// Marker 3 is lost for 8 groups and comes back in every camera on points every client labels
// as marker 2, which is hidden from `marker2_hidden_from` on (0: never measured).
class ClientLabelReacquireTest : public LabellerTest {
 protected:
  Frame3D Back(int marker2_hidden_from) {
    for (int g = 0; g < 48; ++g) {
      Group group = MakeGroup(g, Markers(g));
      for (View& v : group.views) {
        if (g >= 40) v.frame.points.pop_back();
        if (g >= marker2_hidden_from) v.frame.points.erase(v.frame.points.begin() + 2);
      }
      Step(group, 4);
    }
    Group group = MakeGroup(48, Markers(48));
    for (View& v : group.views) {
      v.frame.points.erase(v.frame.points.begin() + 2);
      v.frame.points.back().marker_index = 2;
    }
    return Step(group, 4);
  }
};

TEST_F(ClientLabelReacquireTest, ALostMarkerIsNotFoundOnTheBlobsOfAMarkerNothingPlaces) {
  EXPECT_FALSE(Back(0).markers[3].position_m);
}

TEST_F(ClientLabelReacquireTest, WithoutTheRuleItIs) {
  MarkerLabellerOptions options;
  options.respect_client_labels_of_unplaced = false;
  labeller_ = MarkerLabeller(options);
  const Frame3D frame = Back(0);
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_LT((*frame.markers[3].position_m - Markers(48)[3]).norm(), 1e-6);
}

TEST_F(ClientLabelReacquireTest, TheLabelOfAMarkerLostOnlyLatelyDoesNotStopIt) {
  // Marker 2 still has a place to be searched for: the client's label may be a 2D swap.
  const Frame3D frame = Back(40);
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_LT((*frame.markers[3].position_m - Markers(48)[3]).norm(), 1e-6);
}

// The take starts with the body moving 40 mm a group (4.8 m/s: a foot in swing; 3-4 px in
// every camera here, more than the gate): every track starts in group 0 with nothing to take a
// velocity from.
class FastStartTest : public LabellerTest {
 protected:
  static std::vector<Eigen::Vector3d> FastMarkers(int g) {
    std::vector<Eigen::Vector3d> markers = LabellerTestMarkers(0);
    const Eigen::Vector3d velocity_m_per_group = 0.04 * Eigen::Vector3d(1, 1, 0.5).normalized();
    for (Eigen::Vector3d& x : markers) x += g * velocity_m_per_group;
    return markers;
  }
  // Every marker measured where it is in each of the take's first 12 groups.
  void ExpectEveryMarkerFollowed() {
    for (int g = 0; g < 12; ++g) {
      const Frame3D frame = Step(MakeGroup(g, FastMarkers(g)), 4);
      for (int m = 0; m < 4; ++m) {
        ASSERT_TRUE(frame.markers[m].position_m) << "group " << g << " marker " << m;
        EXPECT_LT((*frame.markers[m].position_m - FastMarkers(g)[m]).norm(), 1e-6);
      }
    }
  }
};

TEST_F(FastStartTest, TracksStartedWithoutAVelocityFindTheirMarkersWhereTheyMovedTo) {
  ExpectEveryMarkerFollowed();
}

TEST_F(FastStartTest, SoDoTheyKnowingTheRigidDistancesOfAFirstPass) {
  for (int g = 0; g < 40; ++g) Step(MakeGroup(g, FastMarkers(g)), 4);
  MarkerLabeller first = labeller_;
  labeller_ = MarkerLabeller();
  labeller_.PrimeFrom(first);
  ExpectEveryMarkerFollowed();
}

// Markers 0-3 and 4 (off marker 1) move as one body along +X, then back along -X from group
// 40; marker 5 stands still 30 mm above where 4 will be at group 44. 4 and 5 are hidden from
// every camera in groups 40-43; at group 44 only 4's blob is back, unlabelled. 5 fits it better
// by distance (30 mm from where it stood, 4 is 75 mm behind where it was), but no live marker
// moves rigidly with 5 to check that; 4's four partners confirm it.
class SupportedFirstTest : public LabellerTest {
 protected:
  static constexpr int kBack = 44;
  static std::vector<Eigen::Vector3d> Body(int g) {
    const double x = g < 40 ? 0.01 * g : 0.39 - 0.015 * (g - 39);
    std::vector<Eigen::Vector3d> markers = LabellerTestMarkers(0);
    markers.push_back(markers[1] + Eigen::Vector3d(0.02, 0.12, 0.06));
    for (Eigen::Vector3d& m : markers) m.x() += x;
    return markers;
  }
  // Who measured 4's blob at group kBack: 4, 5, or -1 (nobody).
  int WhoTookIt(const MarkerLabellerOptions& options = {}) {
    labeller_ = MarkerLabeller(options);
    const Eigen::Vector3d still = Body(kBack)[4] + Eigen::Vector3d(0, 0, 0.03);
    for (int g = 0; g <= kBack; ++g) {
      std::vector<Eigen::Vector3d> markers = Body(g);
      markers.push_back(still);
      Group group = MakeGroup(g, markers);
      if (g >= 40) group = WithoutMarker(WithoutMarker(group, 4), 5);
      if (g == kBack)
        for (int slot = 0; slot < static_cast<int>(pointers_.size()); ++slot)
          AddUnlabelled(&group, slot, markers[4]);
      const Frame3D frame = Step(group, 6);
      if (g < kBack) continue;
      for (int m : {4, 5})
        if (frame.markers[m].position_m &&
            (*frame.markers[m].position_m - markers[4]).norm() < 1e-6)
          return m;
    }
    return -1;
  }
};

TEST_F(SupportedFirstTest, ALostMarkerItsRigidPartnersConfirmIsFoundBeforeOneNoneCanCheck) {
  EXPECT_EQ(WhoTookIt(), 4);
}

TEST_F(LabellerTest, TwoViewsWithoutRigidPartnersDoNotReacquire) {
  for (int g = 0; g < 5; ++g) Step(MakeGroup(g, Markers(g)), 4);  // too short to learn rigidity
  for (int g = 5; g < 12; ++g) {
    Group group = MakeGroup(g, Markers(g));
    for (View& v : group.views) v.frame.points.pop_back();
    Step(group, 4);
  }
  // Back in two cameras only, unlabelled: two views alone can agree on wrong blobs.
  Group group = MakeGroup(12, Markers(12));
  for (View& v : group.views) v.frame.points.pop_back();
  for (int slot : {0, 1}) AddUnlabelled(&group, slot, Markers(12)[3]);
  EXPECT_FALSE(Step(group, 4).markers[3].position_m);
}

// Marker 3 hidden for a group, then back 42 mm off its path, across its rigid partners (their
// distances change by 6-10 mm, within the rigid tolerance): fit 0.38 of the search radius.
class FarPairTest : public LabellerTest {
 protected:
  static Eigen::Vector3d Off(int g) {
    return Markers(g)[3] + 0.042 * Eigen::Vector3d(0, 0.9177546, -0.3971479);
  }
  // Marker 3's points in `views` cameras only, unlabelled, at Off(41).
  bool Reacquired(size_t views) {
    for (int g = 0; g < 40; ++g) Step(MakeGroup(g, Markers(g)), 4);
    Group hidden = MakeGroup(40, Markers(40));
    for (View& v : hidden.views) v.frame.points.pop_back();
    Step(hidden, 4);
    Group group = MakeGroup(41, Markers(41));
    for (View& v : group.views) v.frame.points.pop_back();
    for (size_t slot = 0; slot < views; ++slot)
      AddUnlabelled(&group, static_cast<int>(slot), Off(41));
    const Frame3D frame = Step(group, 4);
    if (frame.markers[3].position_m) {
      EXPECT_LT((*frame.markers[3].position_m - Off(41)).norm(), 1e-6);
    }
    return frame.markers[3].position_m.has_value();
  }
};

TEST_F(FarPairTest, TwoViewsFarOutInTheSearchRadiusAreRefusedWhateverTheirSupport) {
  EXPECT_FALSE(Reacquired(2));
}

TEST_F(FarPairTest, ThreeViewsThereAreTaken) { EXPECT_TRUE(Reacquired(3)); }

TEST_F(FarPairTest, TwoViewsThereAreTakenUpToFarFit) {
  MarkerLabellerOptions options;
  options.two_view_far_fit = options.far_fit;
  labeller_ = MarkerLabeller(options);
  EXPECT_TRUE(Reacquired(2));
}

// Marker 3 in cameras 0 and 1 only (hidden in 2 and 3): right in camera 0, and in camera 1 a
// blob 1.5 px off (a neighbour's, with marker 3 hidden there), where a point on camera 0's ray
// through marker 3 would be: the two views agree on a point 13 mm off. Its distance to marker
// 1 changes by 7 mm, more than a rigid tolerance made narrow (5 mm), and to the other two by
// 2-3 mm, so that Validate (which drops a marker breaking most of its distances) keeps it.
class TwoViewRecheckTest : public LabellerTest {
 protected:
  // `groups_before`: groups seen whole before (rigid pairs are known after rigid_min_frames).
  std::optional<Eigen::Vector3d> Measured(double two_view_recheck_px, int groups_before = 40) {
    MarkerLabellerOptions options;
    options.rigid_tolerance_m = 0.005;
    options.two_view_recheck_px = two_view_recheck_px;
    Learn(options, groups_before);
    const int g = groups_before;
    const Eigen::Vector3d truth = Markers(g)[3];
    const Eigen::Vector3d along_ray0 = (truth - pointers_[0]->CenterInWorld()).normalized();
    const auto offset_px = [&](double s) {
      return (*pointers_[1]->ProjectToPixel(truth + s * along_ray0) -
              *pointers_[1]->ProjectToPixel(truth))
          .norm();
    };
    wrong_ = truth + 0.01 * 1.5 / offset_px(0.01) * along_ray0;
    EXPECT_NEAR(offset_px((wrong_ - truth).norm()), 1.5, 0.01);
    Group group = MakeGroup(g, Markers(g));
    for (int slot : {2, 3}) group.views[slot].frame.points.pop_back();
    const auto pixel = pointers_[1]->ProjectToPixel(wrong_);
    group.views[1].frame.points.back().x = pixel->x();
    group.views[1].frame.points.back().y = pixel->y();
    const Frame3D frame = Step(group, 4);
    for (int m = 0; m < 3; ++m) EXPECT_TRUE(frame.markers[m].position_m) << m;
    return frame.markers[3].position_m;
  }
  Eigen::Vector3d wrong_;
};

TEST_F(TwoViewRecheckTest, TwoViewsOneFarFromThePredictionMustFitEveryRigidPartner) {
  EXPECT_FALSE(Measured(1.0));
}

TEST_F(TwoViewRecheckTest, WithoutTheRecheckTheyAreTaken) {
  const auto position = Measured(0);
  ASSERT_TRUE(position);
  EXPECT_LT((*position - wrong_).norm(), 1e-3);
}

TEST_F(TwoViewRecheckTest, NorWhenNoRigidPartnerIsKnownYet) {
  // A lone marker (or one not followed long enough): nothing could confirm two views again.
  const auto position = Measured(1.0, 20);
  ASSERT_TRUE(position);
  EXPECT_LT((*position - wrong_).norm(), 1e-3);
}

// Marker 2 (blobs of area 9) hidden from group 32 on; marker 3 (area 4) hidden in group 40 and
// back in group 41 42 mm off its path (fit 0.38, as in FarPairTest) in cameras 0 and 1, and in
// camera 2 as a blob of area 9: merged-looking for marker 3, which keeps two views beyond
// two_view_far_fit and is refused. For marker 2, lost for 10 groups, the three views lie at fit
// 0.65, far out, and with a rigid tolerance made wide (0.3 m) its partners support them: it
// would be placed on marker 3's blobs, which marker 3 fits better.
class FarBestFitTest : public FarPairTest {
 protected:
  Frame3D Back(bool far_needs_best_fit) {
    MarkerLabellerOptions options;
    options.rigid_tolerance_m = 0.3;
    options.far_needs_best_fit = far_needs_best_fit;
    labeller_ = MarkerLabeller(options);
    const auto sized = [](Group group) {
      for (View& v : group.views) {
        for (auto& p : v.frame.points) {
          if (p.marker_index == 2) p.area_px = 9;
          if (p.marker_index == 3) p.area_px = 4;
        }
      }
      return group;
    };
    for (int g = 0; g < 32; ++g) Step(sized(MakeGroup(g, Markers(g))), 4);
    for (int g = 32; g < 40; ++g) Step(WithoutMarker(sized(MakeGroup(g, Markers(g))), 2), 4);
    Step(WithoutMarker(WithoutMarker(MakeGroup(40, Markers(40)), 2), 3), 4);
    Group group = WithoutMarker(WithoutMarker(MakeGroup(41, Markers(41)), 2), 3);
    for (int slot : {0, 1, 2}) {
      const auto pixel = pointers_[slot]->ProjectToPixel(Off(41));
      group.views[slot].frame.points.push_back(
          {protocol::kUnlabeled, pixel->x(), pixel->y(), slot == 2 ? 9.0f : 4.0f});
    }
    const Frame3D frame = Step(group, 4);
    EXPECT_FALSE(frame.markers[3].position_m);
    return frame;
  }
};

TEST_F(FarBestFitTest, AFarHypothesisOnBlobsAnotherSearchedMarkerFitsBetterIsRefused) {
  EXPECT_FALSE(Back(true).markers[2].position_m);
}

TEST_F(FarBestFitTest, WithoutTheRuleTheWrongMarkerTakesThem) {
  const Frame3D frame = Back(false);
  ASSERT_TRUE(frame.markers[2].position_m);
  EXPECT_LT((*frame.markers[2].position_m - Off(41)).norm(), 1e-6);
}

// Two feet, 1 m up, standing until group 25, then walking along +X at 2.4 m/s: the left one's
// heel, toe 220 mm ahead, fifth metatarsal 190 mm ahead and 55 mm aside, ankle above the heel
// (markers 0-3), the right one its mirror image (4-7). The left toe and fifth metatarsal are
// twins: bones to the heel whose images are the right foot's. The toe is lost from group 20
// (standing: its last velocity 0), the fifth metatarsal from group 30 (walking); at group 36
// the toe's blob alone is back, unlabelled, in 3 cameras: 0.22 m from where the toe was lost,
// 55 mm beside the fifth metatarsal's path, which fits it better. Bones are judged within 30 mm
// (a noisy foot's tolerance: the blob is 22 mm off the fifth metatarsal's heel bone), rigid
// distances within 0.3 m (not at all).
class TwinReacquireTest : public LabellerTest {
 protected:
  static std::vector<Eigen::Vector3d> TwoFeet(int g) {
    const Eigen::Vector3d heel(-0.5 + 0.02 * std::max(0, g - 25), 0.15, 1.0);
    const std::vector<Eigen::Vector3d> left = {heel, heel + Eigen::Vector3d(0.22, 0, -0.02),
                                               heel + Eigen::Vector3d(0.19, 0.055, -0.02),
                                               heel + Eigen::Vector3d(0.02, 0, 0.08)};
    std::vector<Eigen::Vector3d> feet = left;
    for (Eigen::Vector3d x : left) feet.push_back({x.x(), -x.y(), x.z()});
    return feet;
  }
  Frame3D Back(double twin_reacquire_gain_m) {
    MarkerLabellerOptions options;
    options.bone_tolerance_m = 0.03;
    options.rigid_tolerance_m = 0.3;
    options.twin_reacquire_gain_m = twin_reacquire_gain_m;
    labeller_ = MarkerLabeller(options);
    std::vector<Bone> bones;
    for (const int side : {0, 4})
      for (const auto& [from, to] : {std::pair{0, 1}, {0, 2}, {1, 2}, {0, 3}})
        bones.push_back({side + from, side + to});
    labeller_.SetBones(bones);
    labeller_.SetMirrors({4, 5, 6, 7, 0, 1, 2, 3});
    for (int g = 0; g < 36; ++g) {
      Group group = MakeGroup(g, TwoFeet(g));
      if (g >= 20) group = WithoutMarker(group, 1);
      if (g >= 30) group = WithoutMarker(group, 2);
      Step(group, 8);
    }
    Group group = WithoutMarker(WithoutMarker(MakeGroup(36, TwoFeet(36)), 1), 2);
    for (int slot : {0, 1, 2}) AddUnlabelled(&group, slot, TwoFeet(36)[1]);
    return Step(group, 8);
  }
};

TEST_F(TwinReacquireTest, ALostMarkerIsNotFoundWhereItsLostTwinsBoneFitsBetter) {
  const Frame3D frame = Back(0.01);
  EXPECT_FALSE(frame.markers[2].position_m);
  ASSERT_TRUE(frame.markers[1].position_m);
  EXPECT_LT((*frame.markers[1].position_m - TwoFeet(36)[1]).norm(), 1e-6);
}

TEST_F(TwinReacquireTest, WithoutTheRuleTheTwinTakesIt) {
  const Frame3D frame = Back(0);
  ASSERT_TRUE(frame.markers[2].position_m);
  EXPECT_LT((*frame.markers[2].position_m - TwoFeet(36)[1]).norm(), 1e-6);
  EXPECT_FALSE(frame.markers[1].position_m);
}

// Marker 3 hidden for 14 groups (search radius 0.63 m), then back on its path in cameras 0 and
// 1, with a decoy 20 mm off it in cameras 1, 2 and 3 (a neighbour's blobs; the rigid tolerance
// made wide enough for it): fits 0 and 0.03, within 0.05 of each other, where more views win.
class SameFitTest : public LabellerTest {
 protected:
  std::optional<Eigen::Vector3d> Back(double same_distance_m) {
    MarkerLabellerOptions options;
    options.rigid_tolerance_m = 0.05;
    options.same_distance_m = same_distance_m;
    Learn(options);
    for (int g = 40; g < 54; ++g) {
      Group hidden = MakeGroup(g, Markers(g));
      for (View& v : hidden.views) v.frame.points.pop_back();
      Step(hidden, 4);
    }
    Group group = MakeGroup(54, Markers(54));
    for (View& v : group.views) v.frame.points.pop_back();
    truth_ = Markers(54)[3];
    decoy_ = truth_ + Eigen::Vector3d(0, 0, 0.02);
    for (int slot : {0, 1}) AddUnlabelled(&group, slot, truth_);
    for (int slot : {1, 2, 3}) AddUnlabelled(&group, slot, decoy_);
    return Step(group, 4).markers[3].position_m;
  }
  Eigen::Vector3d truth_, decoy_;
};

TEST_F(SameFitTest, ANearlyAsNearHypothesisWithMoreViewsWinsOnlyWithinSameDistance) {
  const auto position = Back(0.01);
  ASSERT_TRUE(position);
  EXPECT_LT((*position - truth_).norm(), 1e-6);
}

TEST_F(SameFitTest, WithoutTheBoundTheDecoysThreeViewsWin) {
  const auto position = Back(1.0);
  ASSERT_TRUE(position);
  EXPECT_LT((*position - decoy_).norm(), 1e-6);
}

TEST_F(LabellerTest, MarkerNamedByOneCameraIsFoundInTheOthersAlongItsEpipolarLines) {
  // Auto-labelling: camera 0 names the markers, the others send unlabelled blobs (shuffled).
  Group group = MakeGroup(0, Markers(0));
  for (size_t v = 1; v < group.views.size(); ++v) {
    auto& points = group.views[v].frame.points;
    for (auto& p : points) p.marker_index = protocol::kUnlabeled;
    std::reverse(points.begin(), points.end());
  }
  const Frame3D frame = Step(group, 4);
  for (int m = 0; m < 4; ++m) {
    ASSERT_TRUE(frame.markers[m].position_m) << m;
    EXPECT_LT((*frame.markers[m].position_m - Markers(0)[m]).norm(), 1e-6) << m;
    EXPECT_EQ(frame.markers[m].camera_slots.size(), 4u) << m;
  }
}

TEST_F(LabellerTest, OneNamedViewAndOneOtherCameraIsNotEnoughToName) {
  // Two cameras always agree somewhere along the epipolar line: a third must confirm.
  Group group = MakeGroup(0, Markers(0));
  group.views.resize(2);
  for (auto& p : group.views[1].frame.points) p.marker_index = protocol::kUnlabeled;
  const Frame3D frame = Step(group, 4);
  for (int m = 0; m < 4; ++m) EXPECT_FALSE(frame.markers[m].position_m) << m;
}

// Camera 0 names the markers; in the others, marker 0's blob (one marker's size) comes flagged
// merged by its client (a hidden neighbour's 2D track found it), the rest unlabelled.
class ClientMergedNamingTest : public LabellerTest {
 protected:
  // `primed`: after a first pass over 40 groups learnt every marker's size (blobs of area 6);
  // `merged_area`: the area of the blobs flagged merged.
  Frame3D NameMarker0(bool name_on_client_merged, bool primed = false, float merged_area = 6) {
    MarkerLabellerOptions options;
    options.name_on_client_merged = name_on_client_merged;
    Learn(options);
    const MarkerLabeller first = labeller_;
    labeller_ = MarkerLabeller(options);
    if (primed) labeller_.PrimeFrom(first);
    Group group = MakeGroup(0, Markers(0));
    for (size_t v = 1; v < group.views.size(); ++v) {
      auto& points = group.views[v].frame.points;
      for (auto& p : points) p.marker_index = protocol::kUnlabeled;
      points[0].marker_index = protocol::kMerged;
      points[0].area_px = merged_area;
    }
    return Step(group, 4);
  }
};

TEST_F(ClientMergedNamingTest, AMarkerOneCameraNamesIsFoundOnBlobsTheOthersFlaggedMerged) {
  const Frame3D frame = NameMarker0(true);
  ASSERT_TRUE(frame.markers[0].position_m);
  EXPECT_LT((*frame.markers[0].position_m - Markers(0)[0]).norm(), 1e-6);
  EXPECT_EQ(frame.markers[0].camera_slots.size(), 4u);
}

TEST_F(ClientMergedNamingTest, WithoutTheRuleItIsNot) {
  EXPECT_FALSE(NameMarker0(false).markers[0].position_m);
}

// Once a first pass learnt marker 0's own size, a flagged blob 1.5 times it is two markers'
// (above merged_min_area_ratio 1.15), though it is not against any marker's size (2.2).
TEST_F(ClientMergedNamingTest, AFirstPassJudgesTheBlobByTheMarkersOwnSize) {
  EXPECT_TRUE(NameMarker0(true, /*primed=*/true, 6).markers[0].position_m);
  EXPECT_FALSE(NameMarker0(true, /*primed=*/true, 9).markers[0].position_m);
  EXPECT_TRUE(NameMarker0(true, /*primed=*/false, 9).markers[0].position_m);
}

// Markers 0-2 labelled by every camera from the take's start; marker 3, hidden from all of them
// for 3 groups, then named by camera 0 and seen by camera 1 only (unlabelled there).
class TwoViewNamingTest : public LabellerTest {
 protected:
  // Whether marker 3 is measured there, by a labeller primed by a first pass over 40 groups
  // (`primed`) or not.
  bool NamedInTwoViews(bool primed, int support = MarkerLabellerOptions{}.two_view_naming_support) {
    MarkerLabellerOptions options;
    options.two_view_naming_support = support;
    options.rigid_naming_support = 0;  // which would name it too (RigidNamingTest)
    StartWithMarker3Hidden(options, primed);
    Group group = MakeGroup(3, Markers(3));
    group.views[1].frame.points[3].marker_index = protocol::kUnlabeled;
    for (size_t v = 2; v < group.views.size(); ++v) group.views[v].frame.points.pop_back();
    const auto position = Step(group, 4).markers[3].position_m;
    if (position) {
      EXPECT_LT((*position - Markers(3)[3]).norm(), 1e-6);
    }
    return position.has_value();
  }
};

TEST_F(TwoViewNamingTest, TwoCamerasNameAMarkerAtTheDistancesAFirstPassLearnt) {
  EXPECT_TRUE(NamedInTwoViews(true));
}

TEST_F(TwoViewNamingTest, NotWithoutAFirstPass) { EXPECT_FALSE(NamedInTwoViews(false)); }

TEST_F(TwoViewNamingTest, NotWhenOff) { EXPECT_FALSE(NamedInTwoViews(true, 0)); }

TEST_F(LabellerTest, APrimedPassForgetsTheDistancesTheFirstMeasuredInAFewGroupsOnly) {
  // The first pass measured marker 3 in its first 3 groups only, 60 mm above where it is (on a
  // ghost), with a bone to marker 0; the primed pass sees it where it is.
  const auto first_pass = [&](int ghost_groups) {
    MarkerLabeller first;
    first.SetBones({{0, 3}});
    labeller_ = first;
    for (int g = 0; g < 40; ++g) {
      std::vector<Eigen::Vector3d> markers = Markers(g);
      markers[3].z() += 0.06;
      Group group = MakeGroup(g, markers);
      if (g >= ghost_groups)
        for (View& view : group.views) view.frame.points.pop_back();
      Step(group, 4);
    }
    return labeller_;
  };
  for (const int ghost_groups : {3, 40}) {
    const MarkerLabeller first = first_pass(ghost_groups);
    labeller_ = MarkerLabeller();
    labeller_.SetBones({{0, 3}});
    labeller_.PrimeFrom(first);
    const Frame3D frame = Step(MakeGroup(0, Markers(0)), 4);
    // Measured in all 40 groups, the distance is known, and the marker is refused there.
    EXPECT_EQ(frame.markers[3].position_m.has_value(), ghost_groups == 3) << ghost_groups;
  }
}

// Markers 0-2 labelled by every camera from the take's start; marker 3 hidden for 3 groups, then
// seen by cameras 1 and 2 only, unlabelled: no camera names it.
class RigidNamingTest : public LabellerTest {
 protected:
  // Marker 3's position there, `offset_m` from where it is, by a labeller primed by a first
  // pass over 40 groups (`primed`) or not.
  // `area`: of its blobs there (the markers' are 6).
  std::optional<Eigen::Vector3d> NamedByPartners(
      bool primed, const Eigen::Vector3d& offset_m = Eigen::Vector3d::Zero(),
      int support = MarkerLabellerOptions{}.rigid_naming_support, float area = 6) {
    MarkerLabellerOptions options;
    options.rigid_naming_support = support;
    StartWithMarker3Hidden(options, primed);
    std::vector<Eigen::Vector3d> markers = Markers(3);
    markers[3] += offset_m;
    Group group = MakeGroup(3, markers);
    for (size_t v = 0; v < group.views.size(); ++v) {
      auto& points = group.views[v].frame.points;
      if (v == 1 || v == 2) {
        points[3].marker_index = protocol::kUnlabeled;
        points[3].area_px = area;
      } else {
        points.pop_back();
      }
    }
    return Step(group, 4).markers[3].position_m;
  }
};

TEST_F(RigidNamingTest, TwoCamerasAtItsRigidPartnersDistancesNameIt) {
  const auto position = NamedByPartners(true);
  ASSERT_TRUE(position);
  EXPECT_LT((*position - Markers(3)[3]).norm(), 1e-6);
}

TEST_F(RigidNamingTest, NotWithoutAFirstPass) { EXPECT_FALSE(NamedByPartners(false)); }

TEST_F(RigidNamingTest, NotAwayFromThoseDistances) {
  EXPECT_FALSE(NamedByPartners(true, Eigen::Vector3d(0.05, 0, 0)));
}

TEST_F(RigidNamingTest, NotWhenOff) {
  EXPECT_FALSE(NamedByPartners(true, Eigen::Vector3d::Zero(), 0));
}

// Blobs 1.3 times its size (under merge_area_ratio 1.45, over merged_min_area_ratio 1.15): two
// markers' in a camera that sees them merged (a 3-camera run named LSHO 12.7 mm off on two such).
TEST_F(RigidNamingTest, NotOnBlobsLargerThanOneMarker) {
  const int support = MarkerLabellerOptions{}.rigid_naming_support;
  EXPECT_TRUE(NamedByPartners(true, Eigen::Vector3d::Zero(), support, 6.5f));
  EXPECT_FALSE(NamedByPartners(true, Eigen::Vector3d::Zero(), support, 8));
}

// Camera 0 names the markers, the others send unlabelled blobs. Markers 1 and 2 share one blob
// in camera 0: its client sends them at the positions they were given (`area` 0) and the blob
// as merged. Marker 2 is seen by one other camera only, so it cannot be found.
class OneBlobNamingTest : public LabellerTest {
 protected:
  Frame3D NamedOnOneBlob(float area) {
    Group group = MakeGroup(0, Markers(0));
    auto& named = group.views[0].frame.points;
    const Eigen::Vector2d blob =
        (Eigen::Vector2d(named[1].x, named[1].y) + Eigen::Vector2d(named[2].x, named[2].y)) / 2;
    named[1].area_px = area;
    named[2].area_px = area;
    named.push_back({protocol::kMerged, blob.x(), blob.y(), 12});
    for (size_t v = 1; v < group.views.size(); ++v) {
      auto& points = group.views[v].frame.points;
      for (auto& p : points) p.marker_index = protocol::kUnlabeled;
      if (v >= 2) points.erase(points.begin() + 2);
    }
    return Step(group, 4);
  }
};

TEST_F(OneBlobNamingTest, MarkersGivenOnOneBlobAreNamedTogetherOrNotAtAll) {
  const Frame3D frame = NamedOnOneBlob(0.0f);
  EXPECT_FALSE(frame.markers[1].position_m);
  EXPECT_FALSE(frame.markers[2].position_m);
  for (const int m : {0, 3}) {
    ASSERT_TRUE(frame.markers[m].position_m) << m;
    EXPECT_LT((*frame.markers[m].position_m - Markers(0)[m]).norm(), 1e-6) << m;
  }
}

TEST_F(OneBlobNamingTest, MeasuredOnesAreNamedAlone) {
  const Frame3D frame = NamedOnOneBlob(6.0f);
  ASSERT_TRUE(frame.markers[1].position_m);
  EXPECT_LT((*frame.markers[1].position_m - Markers(0)[1]).norm(), 1e-6);
  EXPECT_FALSE(frame.markers[2].position_m);
}

// Marker 1 given 2 px from where the other cameras put it (found there all the same): which one
// is which is not sure.
TEST_F(OneBlobNamingTest, MarkersGivenOffWhereTheOthersSeeThemAreNotNamed) {
  Group group = MakeGroup(0, Markers(0));
  for (const int m : {1, 2}) group.views[0].frame.points[m].area_px = 0.0f;
  group.views[0].frame.points[1].x += 2.0;
  group.views[0].frame.points.push_back({protocol::kMerged, 320, 240, 12});
  for (size_t v = 1; v < group.views.size(); ++v)
    for (auto& p : group.views[v].frame.points) p.marker_index = protocol::kUnlabeled;
  const Frame3D frame = Step(group, 4);
  EXPECT_FALSE(frame.markers[1].position_m);
  EXPECT_FALSE(frame.markers[2].position_m);
  EXPECT_TRUE(frame.markers[0].position_m);
}

TEST_F(OneBlobNamingTest, MarkersGivenOnOneBlobAllFoundAreNamed) {
  Group group = MakeGroup(0, Markers(0));
  for (const int m : {1, 2}) group.views[0].frame.points[m].area_px = 0.0f;
  group.views[0].frame.points.push_back({protocol::kMerged, 320, 240, 12});
  for (size_t v = 1; v < group.views.size(); ++v)
    for (auto& p : group.views[v].frame.points) p.marker_index = protocol::kUnlabeled;
  const Frame3D frame = Step(group, 4);
  for (int m = 0; m < 4; ++m) {
    ASSERT_TRUE(frame.markers[m].position_m) << m;
    EXPECT_LT((*frame.markers[m].position_m - Markers(0)[m]).norm(), 1e-6) << m;
  }
}

// Camera 0 names a marker that cameras 1 (near camera 0: a short baseline) and 2 (far off to the
// side) see unlabelled, camera 1's point 0.12 px off. The pairs 0-1 and 0-2 place it 13 mm apart
// along camera 0's ray, each on the same three points: one match, not two rivals.
TEST(MatchAcrossCameras, OneMarkerFoundFromTwoPairsOfViewsIsNoRivalToItself) {
  const Eigen::Vector3d target(0, 0, 1), marker(0.05, 0.02, 1.1);
  const std::vector<Camera> cameras = {testing::LookAtCamera({4, 0, 2}, target),
                                       testing::LookAtCamera({4, 0.3, 2}, target),
                                       testing::LookAtCamera({0, 8, 2}, target)};
  const std::vector<const Camera*> pointers = {&cameras[0], &cameras[1], &cameras[2]};
  Group group;
  for (int slot = 0; slot < 3; ++slot) {
    View view;
    view.camera_slot = slot;
    const Eigen::Vector2d pixel = *cameras[slot].ProjectToPixel(marker);
    const double off_px = slot == 1 ? 0.12 : 0.0;
    view.frame.points.push_back(
        {slot == 0 ? 0 : protocol::kUnlabeled, pixel.x() + off_px, pixel.y(), 6.0f});
    group.views.push_back(view);
  }
  MarkerLabeller labeller;
  labeller.Relabel(&group, pointers, 1);
  for (int slot = 0; slot < 3; ++slot)
    EXPECT_EQ(group.views[slot].frame.points[0].marker_index, 0) << slot;
}

// n markers given on one blob in camera 0 (each seen apart by the others): at most
// max_given_on_one_blob are told apart (every assignment is tried), more are named none.
class ManyGivenTest : public LabellerTest {
 protected:
  int NamedOfGivenOnOneBlob(int n) {
    labeller_ = MarkerLabeller();
    std::vector<Eigen::Vector3d> markers;
    for (int m = 0; m < n; ++m) markers.push_back({0.15 * m - 0.4, 0.1 * (m % 2), 1.0 + 0.07 * m});
    Group group = MakeGroup(0, markers);
    for (auto& p : group.views[0].frame.points) p.area_px = 0.0f;
    group.views[0].frame.points.push_back({protocol::kMerged, 320, 240, 40});
    for (size_t v = 1; v < group.views.size(); ++v)
      for (auto& p : group.views[v].frame.points) p.marker_index = protocol::kUnlabeled;
    const Frame3D frame = Step(group, n);
    int named = 0;
    for (int m = 0; m < n; ++m) {
      if (!frame.markers[m].position_m) continue;
      EXPECT_LT((*frame.markers[m].position_m - markers[m]).norm(), 1e-6) << m;
      ++named;
    }
    return named;
  }
};

TEST_F(ManyGivenTest, AtMostAFewMarkersGivenOnOneBlobAreToldApart) {
  const int most = MarkerLabellerOptions{}.max_given_on_one_blob;
  EXPECT_EQ(NamedOfGivenOnOneBlob(most), most);
  EXPECT_EQ(NamedOfGivenOnOneBlob(most + 1), 0);
}

// Marker 3 seen for 5 groups, hidden for 40 (longer than it is extrapolated), then back 35 cm
// from where it would be (re-taped): too far out in the search radius to be re-acquired
// without rigid partners, which it never had time to get. Camera 0's client names it; the
// cameras in `unlabelled` see it unlabelled; the others do not see it.
class LongLostTest : public LabellerTest {
 protected:
  // `also_lost`: marker 2 is hidden from group 5 on too.
  Frame3D Back(const std::vector<int>& unlabelled, bool also_lost = false) {
    for (int g = 0; g < 5; ++g) Step(MakeGroup(g, Markers(g)), 4);
    for (int g = 5; g < 45; ++g) {
      Group group = MakeGroup(g, Markers(g));
      for (View& v : group.views) v.frame.points.pop_back();
      if (also_lost)
        for (View& v : group.views) v.frame.points.pop_back();
      Step(group, 4);
    }
    std::vector<Eigen::Vector3d> markers = Markers(45);
    markers[3] += Eigen::Vector3d(0, 0, 0.35);
    Group group = MakeGroup(45, markers);
    for (int slot = 1; slot < static_cast<int>(group.views.size()); ++slot) {
      auto& points = group.views[slot].frame.points;
      if (std::find(unlabelled.begin(), unlabelled.end(), slot) == unlabelled.end())
        points.pop_back();
      else
        points.back().marker_index = protocol::kUnlabeled;
    }
    if (also_lost)
      for (View& v : group.views) v.frame.points.erase(v.frame.points.begin() + 2);
    truth_ = markers[3];
    return Step(group, 4);
  }
  Eigen::Vector3d truth_;
};

TEST_F(LongLostTest, AMarkerLostForLongerThanItIsExtrapolatedIsNamedAgainLikeANewOne) {
  const Frame3D frame = Back({1, 2});  // one name and two cameras that agree: as for a new one
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_LT((*frame.markers[3].position_m - truth_).norm(), 1e-6);
}

TEST_F(LongLostTest, ANameAndOneOtherCameraAreNotEnough) {
  EXPECT_FALSE(Back({1}).markers[3].position_m);
}

TEST_F(LongLostTest, NotWhereAnotherMarkerNothingPlacesCouldBe) {
  // Marker 2, lost as long, could be anywhere (no bones): the client's name may be on its blob.
  const Frame3D frame = Back({1, 2}, /*also_lost=*/true);
  EXPECT_FALSE(frame.markers[3].position_m);
}

// Marker 3 moved 30 mm away from the other three in one group (on another marker's blobs):
// its distances to them grow by 27-29 mm, within a rigid tolerance made wide (50 mm, as noisy
// measurements widen a pair's deviation) but beyond the step a pair may make in one group.
class PairStepTest : public LabellerTest {
 protected:
  std::optional<Eigen::Vector3d> Stepped(double max_pair_step_m) {
    MarkerLabellerOptions options;
    options.rigid_tolerance_m = 0.05;
    options.max_pair_step_m = max_pair_step_m;
    Learn(options);
    std::vector<Eigen::Vector3d> markers = Markers(40);
    markers[3] -= 0.03 * Eigen::Vector3d(0, 0.406, 0.914);
    moved_ = markers[3];
    const Frame3D frame = Step(MakeGroup(40, markers), 4);
    for (int m = 0; m < 3; ++m) EXPECT_TRUE(frame.markers[m].position_m) << m;
    return frame.markers[3].position_m;
  }
  Eigen::Vector3d moved_;
};

TEST_F(PairStepTest, AMarkerWhoseRigidDistancesJumpedIsDropped) { EXPECT_FALSE(Stepped(0.025)); }

TEST_F(PairStepTest, WithoutTheStepBoundItIsTaken) {
  const auto position = Stepped(0);
  ASSERT_TRUE(position);
  EXPECT_LT((*position - moved_).norm(), 1e-6);
}

TEST_F(LabellerTest, ValidateDropsAMarkerThatJumpedAwayFromItsTrack) {
  for (int g = 0; g < 10; ++g) Step(MakeGroup(g, Markers(g)), 4);
  Group group = MakeGroup(10, Markers(10));
  Frame3D frame = TriangulateGroup(group, pointers_, 4);
  *frame.markers[0].position_m += Eigen::Vector3d(0.1, 0, 0);  // 10 cm in 1/120 s
  EXPECT_EQ(labeller_.Validate(&frame), 1);
  EXPECT_FALSE(frame.markers[0].position_m);
  EXPECT_TRUE(frame.markers[1].position_m);
}

// Markers(g) plus `extra` offsets from markers[anchor] that no client names (unlabelled).
std::vector<Eigen::Vector3d> WithUnnamed(
    int g, const std::vector<std::pair<int, Eigen::Vector3d>>& extra) {
  std::vector<Eigen::Vector3d> markers = LabellerTestMarkers(g);
  const std::vector<Eigen::Vector3d> base = markers;
  for (const auto& [anchor, offset] : extra) markers.push_back(base[anchor] + offset);
  return markers;
}

class BoneNamingTest : public LabellerTest {
 protected:
  // Group g with markers 0-3 named by every client and the rest unlabelled everywhere.
  Group UnnamedGroup(int g, const std::vector<Eigen::Vector3d>& markers) const {
    Group group = MakeGroup(g, markers);
    for (View& v : group.views)
      for (auto& p : v.frame.points)
        if (p.marker_index >= 4) p.marker_index = protocol::kUnlabeled;
    return group;
  }
  Frame3D StepUnnamed(int g, const std::vector<Eigen::Vector3d>& markers) {
    return Step(UnnamedGroup(g, markers), static_cast<int>(markers.size()));
  }
  int GroupsToName() const { return MarkerLabellerOptions{}.name_by_bones_groups; }
};

TEST_F(BoneNamingTest, AMarkerNoCameraNamesIsNamedFromItsBoneAfterConsecutiveGroups) {
  labeller_.SetBones({{1, 4}});
  const std::vector<std::pair<int, Eigen::Vector3d>> extra = {{1, {0.02, 0.12, 0.06}}};
  int named_at = -1;
  for (int g = 0; g < 30; ++g) {
    const auto markers = WithUnnamed(g, extra);
    const Frame3D frame = StepUnnamed(g, markers);
    if (named_at < 0 && frame.markers[4].position_m) named_at = g;
    if (named_at >= 0) {
      ASSERT_TRUE(frame.markers[4].position_m) << "group " << g;
      EXPECT_LT((*frame.markers[4].position_m - markers[4]).norm(), 1e-6) << "group " << g;
    }
  }
  // Not on sight: its bone partner is live from group 1, then GroupsToName() decisions.
  EXPECT_EQ(named_at, GroupsToName());
}

TEST_F(BoneNamingTest, AMarkerNamedFromItsBoneGivesTheOrphansItFollowedAsEarlierMeasurements) {
  labeller_.SetBones({{1, 4}});
  const std::vector<std::pair<int, Eigen::Vector3d>> extra = {{1, {0.02, 0.12, 0.06}}};
  std::vector<std::vector<Eigen::Vector3d>> truth;
  for (int g = 0; g <= GroupsToName(); ++g) {
    truth.push_back(WithUnnamed(g, extra));
    StepUnnamed(g, truth.back());
    if (g < GroupsToName()) {
      EXPECT_TRUE(labeller_.earlier().empty()) << "group " << g;
    }
  }
  // Named at GroupsToName(): decided in groups 1 .. GroupsToName() (its partner is live from
  // group 1), so groups 1 .. GroupsToName() - 1 were its own points before it had its name.
  const std::vector<EarlierMeasurement>& earlier = labeller_.earlier();
  ASSERT_EQ(static_cast<int>(earlier.size()), GroupsToName() - 1);
  for (int k = 0; k < GroupsToName() - 1; ++k) {
    EXPECT_EQ(earlier[k].sequence, static_cast<uint64_t>(k + 1));
    EXPECT_EQ(earlier[k].marker, 4);
    EXPECT_LT((earlier[k].position_m - truth[k + 1][4]).norm(), 1e-6) << k;
  }
  StepUnnamed(GroupsToName() + 1, WithUnnamed(GroupsToName() + 1, extra));
  EXPECT_TRUE(labeller_.earlier().empty());  // given once
}

TEST_F(BoneNamingTest, AMarkerNamedOnTheOrphanOfALiveMarkerInItsPlaceTakesThatMarkersTrack) {
  // Marker 4 (a bone to marker 1) and marker 5 (a bone to marker 3); every client names marker
  // 5's blob 4 (as a naming camera whose 2D tracker took a neighbour's blob) and leaves marker
  // 4's unlabelled. Marker 5, named from its bone on the one orphan (marker 4's blob), finds
  // the live "4" nearer its partner: the live track becomes 5, the orphan 4.
  const std::vector<std::pair<int, Eigen::Vector3d>> extra = {{1, {0.02, 0.12, 0.06}},
                                                              {3, {0.02, -0.1, 0.05}}};
  for (const double min_gain_m : {MarkerLabellerOptions{}.name_exchange_min_gain_m, 0.0}) {
    MarkerLabellerOptions options;
    options.name_exchange_min_gain_m = min_gain_m;
    labeller_ = MarkerLabeller(options);
    labeller_.SetBones({{1, 4}, {3, 5}});
    Frame3D frame;
    std::vector<Eigen::Vector3d> markers;
    for (int g = 0; g < 30; ++g) {
      markers = WithUnnamed(g, extra);
      Group group = UnnamedGroup(g, markers);
      for (View& v : group.views) v.frame.points[5].marker_index = 4;
      frame = Step(group, 6);
    }
    ASSERT_TRUE(frame.markers[4].position_m && frame.markers[5].position_m) << min_gain_m;
    // Without the rule, each is measured where the other is.
    const int four = min_gain_m > 0 ? 4 : 5, five = min_gain_m > 0 ? 5 : 4;
    EXPECT_LT((*frame.markers[4].position_m - markers[four]).norm(), 1e-6) << min_gain_m;
    EXPECT_LT((*frame.markers[5].position_m - markers[five]).norm(), 1e-6) << min_gain_m;
  }
}

TEST_F(BoneNamingTest, TwoUnnamedMarkersTakeTheOrphansNearTheirOwnPartners) {
  // Marker 1 is at +0.1 X and marker 2 at -0.1 X: 4 hangs off 1 and 5 off 2, 8 cm each.
  labeller_.SetBones({{1, 4}, {2, 5}});
  const std::vector<std::pair<int, Eigen::Vector3d>> extra = {{1, {0.03, 0.07, 0.03}},
                                                              {2, {-0.03, 0.07, 0.03}}};
  for (int g = 0; g < 30; ++g) StepUnnamed(g, WithUnnamed(g, extra));
  const auto markers = WithUnnamed(30, extra);
  const Frame3D frame = StepUnnamed(30, markers);
  for (int m : {4, 5}) {
    ASSERT_TRUE(frame.markers[m].position_m) << m;
    EXPECT_LT((*frame.markers[m].position_m - markers[m]).norm(), 1e-6) << m;
  }
}

TEST_F(BoneNamingTest, AGhostOnTheBlobsOfTwoOrphansIsNoRivalToThem) {
  // Marker 4 hangs off 1. A ghost 12 mm in front of it along camera 0's ray through it: marker
  // 5 is on camera 1's ray through the ghost, 25 cm behind it, and camera 2 has a stray blob
  // where the ghost is. Three cameras agree on the ghost, 12 mm from 4: too close to tell them
  // apart by the bone, but it shares a blob with orphan 4 and one with orphan 5, which 4 cameras
  // confirm.
  labeller_.SetBones({{1, 4}});
  const Eigen::Vector3d camera0 = cameras_[0]->CenterInWorld();
  const Eigen::Vector3d camera1 = cameras_[1]->CenterInWorld();
  int named_at = -1;
  for (int g = 0; g < 30 && named_at < 0; ++g) {
    std::vector<Eigen::Vector3d> markers = WithUnnamed(g, {{1, {0.03, 0.07, 0.03}}});
    const Eigen::Vector3d ghost = markers[4] - 0.012 * (markers[4] - camera0).normalized();
    markers.push_back(ghost + 0.25 * (ghost - camera1).normalized());
    Group group = UnnamedGroup(g, markers);
    const auto stray = pointers_[2]->ProjectToPixel(ghost);
    group.views[2].frame.points.push_back({protocol::kUnlabeled, stray->x(), stray->y(), 6});
    const Frame3D frame = Step(group, 6);
    if (frame.markers[4].position_m) {
      named_at = g;
      EXPECT_LT((*frame.markers[4].position_m - markers[4]).norm(), 1e-6);
    }
  }
  EXPECT_EQ(named_at, GroupsToName());
}

// Marker 4 hangs off marker 1, named by every client for 40 groups; then hidden from every
// camera for longer than it is extrapolated; then back, unlabelled everywhere, on the other side
// of marker 1 at the same distance (the rigid distances to 0, 2 and 3 broken, so no search for
// a lost marker finds it), with `decoys` unlabelled too.
class LostLongNamingTest : public BoneNamingTest {
 protected:
  static constexpr int kBackAt = 41 + MarkerLabellerOptions{}.max_extrapolation_groups;
  // The first group marker 4 is measured at its place from kBackAt on (-1: never), and whether
  // anything else was measured as 4 then.
  std::pair<int, bool> Back(const std::vector<Eigen::Vector3d>& decoys) {
    labeller_.SetBones({{1, 4}});
    const Eigen::Vector3d before(0.02, 0.12, 0.06), after(0.02, -0.12, 0.06);
    for (int g = 0; g < kBackAt; ++g) {
      Group group = MakeGroup(g, WithUnnamed(g, {{1, before}}));
      Step(g < 40 ? group : WithoutMarker(group, 4), 5 + static_cast<int>(decoys.size()));
    }
    for (int g = kBackAt; g < kBackAt + 20; ++g) {
      std::vector<std::pair<int, Eigen::Vector3d>> extra = {{1, after}};
      for (const Eigen::Vector3d& decoy : decoys) extra.push_back({1, decoy});
      const auto markers = WithUnnamed(g, extra);
      const Frame3D frame = StepUnnamed(g, markers);
      if (!frame.markers[4].position_m) continue;
      if ((*frame.markers[4].position_m - markers[4]).norm() > 1e-6) return {g, true};
      return {g, false};
    }
    return {-1, false};
  }
};

TEST_F(LostLongNamingTest, AMarkerLostLongIsNamedAgainFromItsBones) {
  const auto [named_at, elsewhere] = Back({});
  EXPECT_FALSE(elsewhere);
  EXPECT_GE(named_at, kBackAt);
  EXPECT_LT(named_at, kBackAt + GroupsToName() + 1);
}

TEST_F(LostLongNamingTest, ByTheLengthItLearntNotByNearness) {
  // A blob 58 mm from marker 1, nearer than 4's 136 mm: by mean distance it would be 4's.
  const auto [named_at, elsewhere] = Back({{0.0, -0.05, 0.03}});
  EXPECT_FALSE(elsewhere);
  EXPECT_GE(named_at, kBackAt);
}

TEST_F(LostLongNamingTest, NotWhereNoBlobFitsThatLength) {
  // As Back({}), but 4 back 40 mm farther from marker 1 than it ever was.
  labeller_.SetBones({{1, 4}});
  const Eigen::Vector3d before(0.02, 0.12, 0.06), after(0.02, -0.155, 0.08);
  for (int g = 0; g < kBackAt + 20; ++g) {
    const bool back = g >= kBackAt;
    Group group = back ? UnnamedGroup(g, WithUnnamed(g, {{1, after}}))
                       : MakeGroup(g, WithUnnamed(g, {{1, before}}));
    const Frame3D frame = Step(g < 40 || back ? group : WithoutMarker(group, 4), 5);
    if (!back) continue;
    EXPECT_FALSE(frame.markers[4].position_m) << "group " << g;
    // Nor its blobs before given as earlier measurements (Validate drops a point named there,
    // not those).
    EXPECT_TRUE(labeller_.earlier().empty()) << "group " << g;
  }
}

TEST_F(BoneNamingTest, TwoMarkersWithTheSameBonePartnersAreNeverNamed) {
  // 4 and 5 both hang off marker 1 only, as LTOE and LMT5 off LHEE: the bones cannot tell
  // them apart, so neither gets a name (a wrong one would be worse than none).
  labeller_.SetBones({{1, 4}, {1, 5}, {4, 5}});
  const std::vector<std::pair<int, Eigen::Vector3d>> extra = {{1, {0.02, 0.1, 0.05}},
                                                              {1, {0.03, -0.1, 0.06}}};
  for (int g = 0; g < 40; ++g) {
    const Frame3D frame = StepUnnamed(g, WithUnnamed(g, extra));
    EXPECT_FALSE(frame.markers[4].position_m) << "group " << g;
    EXPECT_FALSE(frame.markers[5].position_m) << "group " << g;
  }
}

// Two feet, as in the CMU set: markers 1 and 2 are the left and right heels, 4 and 5 the right
// toe and fifth metatarsal (named by every client), 6 and 7 the left ones (named by none).
class MirrorNamingTest : public BoneNamingTest {
 protected:
  void SetUp() override {
    BoneNamingTest::SetUp();
    labeller_.SetBones({{2, 4}, {2, 5}, {4, 5}, {1, 6}, {1, 7}, {6, 7}});
  }
  // Toe 220 mm and metatarsal 185 mm from the heel, on both feet unless `right_mt5` moves
  // the right metatarsal.
  static std::vector<Eigen::Vector3d> Feet(int g, const Eigen::Vector3d& right_mt5) {
    return WithUnnamed(g, {{2, {-0.02, 0.2, -0.09}},
                           {2, right_mt5},
                           {1, {0.02, 0.2, -0.09}},
                           {1, {0.07, 0.16, -0.06}}});
  }
  Frame3D StepLeftUnnamed(int g, const std::vector<Eigen::Vector3d>& markers) {
    Group group = MakeGroup(g, markers);
    for (View& v : group.views)
      for (auto& p : v.frame.points)
        if (p.marker_index >= 6) p.marker_index = protocol::kUnlabeled;
    return Step(group, static_cast<int>(markers.size()));
  }
};

TEST_F(MirrorNamingTest, TwinsOffOneMarkerAreNamedByTheLengthsOfTheirMirroredBones) {
  labeller_.SetMirrors({-1, 2, 1, -1, 6, 7, 4, 5});
  const Eigen::Vector3d right_mt5(-0.07, 0.16, -0.06);
  int named_at = -1;
  for (int g = 0; g < 60; ++g) {
    const auto markers = Feet(g, right_mt5);
    const Frame3D frame = StepLeftUnnamed(g, markers);
    if (named_at < 0 && frame.markers[6].position_m) named_at = g;
    if (named_at < 0) continue;
    for (int m : {6, 7}) {
      ASSERT_TRUE(frame.markers[m].position_m) << m << " group " << g;
      EXPECT_LT((*frame.markers[m].position_m - markers[m]).norm(), 1e-6) << m << " group " << g;
    }
  }
  // The right foot's bones measured in rigid_min_frames groups, then GroupsToName() decisions.
  EXPECT_EQ(named_at, MarkerLabellerOptions{}.rigid_min_frames + GroupsToName() - 1);
}

TEST_F(MirrorNamingTest, PrimedByAFirstPassTheTwinsAreNamedWithoutWaitingForTheMirroredBones) {
  labeller_.SetMirrors({-1, 2, 1, -1, 6, 7, 4, 5});
  const Eigen::Vector3d right_mt5(-0.07, 0.16, -0.06);
  for (int g = 0; g < 60; ++g) StepLeftUnnamed(g, Feet(g, right_mt5));  // the first pass
  MarkerLabeller first_pass = labeller_;
  labeller_ = MarkerLabeller{};
  labeller_.SetBones({{2, 4}, {2, 5}, {4, 5}, {1, 6}, {1, 7}, {6, 7}});
  labeller_.SetMirrors({-1, 2, 1, -1, 6, 7, 4, 5});
  labeller_.PrimeFrom(first_pass);
  int named_at = -1;
  for (int g = 0; g < 40 && named_at < 0; ++g) {
    const auto markers = Feet(g, right_mt5);
    const Frame3D frame = StepLeftUnnamed(g, markers);
    if (!frame.markers[6].position_m) continue;
    named_at = g;
    for (int m : {6, 7}) {
      ASSERT_TRUE(frame.markers[m].position_m) << m;
      EXPECT_LT((*frame.markers[m].position_m - markers[m]).norm(), 1e-6) << m;
    }
  }
  // The right foot's bones known from group 0: their partner live from group 1, then
  // GroupsToName() decisions (not rigid_min_frames + GroupsToName() - 1 as in one pass).
  EXPECT_EQ(named_at, GroupsToName());
}

TEST_F(MirrorNamingTest, TwinsWhoseMirroredBonesAreAlikeAreNeverNamed) {
  labeller_.SetMirrors({-1, 2, 1, -1, 6, 7, 4, 5});
  // The right metatarsal as far from its heel as the toe (220 mm): no length tells them apart.
  const Eigen::Vector3d right_mt5(-0.07, 0.2, -0.05);
  for (int g = 0; g < 60; ++g) {
    const Frame3D frame = StepLeftUnnamed(g, Feet(g, right_mt5));
    EXPECT_FALSE(frame.markers[6].position_m) << "group " << g;
    EXPECT_FALSE(frame.markers[7].position_m) << "group " << g;
  }
}

TEST_F(MirrorNamingTest, WithoutMirrorsTheTwinsAreNeverNamed) {
  for (int g = 0; g < 60; ++g) {
    const Frame3D frame = StepLeftUnnamed(g, Feet(g, {-0.07, 0.16, -0.06}));
    EXPECT_FALSE(frame.markers[6].position_m) << "group " << g;
    EXPECT_FALSE(frame.markers[7].position_m) << "group " << g;
  }
}

// An ankle (4) off a shin (1) and a heel (5) off a toe and metatarsal (6, 7), as the CMU
// walk's left foot at frame 13; the right leg the same (8-12: shin, ankle, heel, toe,
// metatarsal), 0.4 m to the side. Bones shin-ankle, ankle-heel, heel-toe, heel-metatarsal. The
// ankle is nearer the shin than the heel is, and nearer the toe and metatarsal too: by their
// mean distances both want the ankle's orphan.
class ContestedNamingTest : public BoneNamingTest {
 protected:
  void Reset(const MarkerLabellerOptions& options) {
    labeller_ = MarkerLabeller(options);
    labeller_.SetBones({{1, 4}, {4, 5}, {5, 6}, {5, 7}, {8, 9}, {9, 10}, {10, 11}, {10, 12}});
    labeller_.SetMirrors({-1, 8, -1, -1, 9, 10, 11, 12, 1, 4, 5, 6, 7});
  }
  static std::vector<Eigen::Vector3d> Legs(int g) {
    const Eigen::Vector3d ankle(-0.174, -0.073, -0.135), heel(-0.200, -0.142, -0.100),
        toe(-0.134, -0.074, -0.304), mt5(-0.168, -0.047, -0.271), side(-0.4, 0, 0);
    return WithUnnamed(g, {{1, ankle},
                           {1, heel},
                           {1, toe},
                           {1, mt5},
                           {1, side},
                           {1, side + ankle},
                           {1, side + heel},
                           {1, side + toe},
                           {1, side + mt5}});
  }
  // Groups 0 .. groups - 1 with the left ankle and heel unlabelled everywhere and the right
  // leg hidden before group `right_from`; whether 4 and 5 ended on their own markers or on
  // each other's, and the first group both were measured (-1: never).
  struct Named {
    bool own = false, exchanged = false;
    int at = -1;
  };
  Named Run(int groups, int right_from = 0) {
    Named named;
    for (int g = 0; g < groups; ++g) {
      const auto markers = Legs(g);
      Group group = MakeGroup(g, markers);
      for (View& v : group.views) {
        auto& points = v.frame.points;
        for (auto& p : points)
          if (p.marker_index == 4 || p.marker_index == 5) p.marker_index = protocol::kUnlabeled;
        if (g < right_from)
          points.erase(std::remove_if(points.begin(), points.end(),
                                      [](const auto& p) { return p.marker_index >= 8; }),
                       points.end());
      }
      const Frame3D frame = Step(group, static_cast<int>(markers.size()));
      const auto at = [&](int m, int on) {
        return frame.markers[m].position_m &&
               (*frame.markers[m].position_m - markers[on]).norm() < 1e-6;
      };
      if (named.at < 0 && frame.markers[4].position_m && frame.markers[5].position_m) named.at = g;
      named.own = at(4, 4) && at(5, 5);
      named.exchanged = at(4, 5) && at(5, 4);
    }
    return named;
  }
};

TEST_F(ContestedNamingTest, MarkersBothNearestOneOrphanAreNamedByTheirMirroredBones) {
  Reset({});
  EXPECT_TRUE(Run(40).own);
}

TEST_F(ContestedNamingTest, WithoutTheRuleTheHeelTakesTheAnklesOrphan) {
  MarkerLabellerOptions options;
  options.mirror_contest_fit_m = 0;
  Reset(options);
  EXPECT_TRUE(Run(40).exchanged);
}

TEST_F(ContestedNamingTest, TheyWaitForTheMirroredBones) {
  Reset({});
  const Named named = Run(60, 20);
  EXPECT_TRUE(named.own);
  EXPECT_GT(named.at, 20);
}

TEST_F(ContestedNamingTest, ButNotForeverThenTheirDistancesDecide) {
  MarkerLabellerOptions options;
  Reset(options);
  const Named named = Run(options.mirror_contest_wait_groups + 20, 1000);
  EXPECT_GT(named.at, options.mirror_contest_wait_groups);
  EXPECT_TRUE(named.exchanged);  // the exchange the rule is for
}

TEST_F(ContestedNamingTest, MarkersWithNoMirrorImageDoNotWait) {
  MarkerLabellerOptions options;
  Reset(options);
  labeller_.SetMirrors({});
  const Named named = Run(40);
  EXPECT_LT(named.at, options.mirror_contest_wait_groups);
  EXPECT_TRUE(named.exchanged);
}

TEST_F(ContestedNamingTest, NorMarkersWithABoneToTheirOwnMirrorImage) {
  // As LFHD-RFHD: the ankle's bone to the shin would be its own mirror image, known only once
  // the ankle is named.
  MarkerLabellerOptions options;
  Reset(options);
  labeller_.SetMirrors({-1, 4, -1, -1, 1, 10, 11, 12, -1, -1, 5, 6, 7});
  const Named named = Run(40, 1000);
  EXPECT_LT(named.at, options.mirror_contest_wait_groups);
  EXPECT_TRUE(named.exchanged);
}

// The marker set's pose (MarkerSet::pose_m) gives the left foot's bone lengths from the start.
class PoseNamingTest : public MirrorNamingTest {
 protected:
  // The left heel, toe and metatarsal of group 0, the metatarsal moved along its bone to
  // `mt5_length_m` from the heel (the foot in the pose need not be the foot in the take).
  void SetLeftFootPose(double mt5_length_m, bool name_by_pose = true) {
    MarkerLabellerOptions options;
    options.name_by_pose = name_by_pose;
    labeller_ = MarkerLabeller(options);
    labeller_.SetBones({{2, 4}, {2, 5}, {4, 5}, {1, 6}, {1, 7}, {6, 7}});
    const auto markers = Feet(0, {-0.07, 0.16, -0.06});
    std::vector<std::optional<Eigen::Vector3d>> pose_m(markers.size());
    pose_m[1] = markers[1];
    pose_m[6] = markers[6];
    pose_m[7] = markers[1] + (markers[7] - markers[1]).normalized() * mt5_length_m;
    labeller_.SetPose(pose_m);
  }
  // The group at which both left markers were first named (-1: never), checking them after.
  int NamedAt(int groups) {
    int named_at = -1;
    for (int g = 0; g < groups; ++g) {
      const auto markers = Feet(g, {-0.07, 0.16, -0.06});
      const Frame3D frame = StepLeftUnnamed(g, markers);
      if (named_at < 0 && frame.markers[6].position_m && frame.markers[7].position_m) named_at = g;
      if (named_at < 0) continue;
      for (int m : {6, 7}) {
        EXPECT_TRUE(frame.markers[m].position_m) << m << " group " << g;
        if (frame.markers[m].position_m) {
          EXPECT_LT((*frame.markers[m].position_m - markers[m]).norm(), 1e-6) << m << " g " << g;
        }
      }
    }
    return named_at;
  }
};

TEST_F(PoseNamingTest, TwinsAreNamedByThePoseBeforeAnyBoneIsMeasured) {
  SetLeftFootPose(0.184);  // as in the take (toe 220 mm, metatarsal 184 mm)
  // Their partner (the heel) live from group 1, then GroupsToName() decisions: no mirrored
  // bone has to be learnt first (rigid_min_frames groups).
  EXPECT_EQ(NamedAt(40), GroupsToName());
}

TEST_F(PoseNamingTest, AMarkerThatFitsItsPoseBadlyTakesTheOrphanLeftOver) {
  // The pose's metatarsal is 16 mm farther from the heel than in the take: the metatarsal's
  // own orphan (16 mm off) fits it barely better than the toe's (20 mm off), so it cannot
  // decide alone; the toe, which fits its own exactly, decides first and leaves it the other.
  SetLeftFootPose(0.200);
  EXPECT_EQ(NamedAt(40), GroupsToName());
}

TEST_F(PoseNamingTest, NoPoseOfTheTwinsNoName) {
  SetLeftFootPose(0.184);
  labeller_.SetPose({});
  EXPECT_EQ(NamedAt(40), -1);
}

TEST_F(PoseNamingTest, ThePoseIsNotUsedUnlessAskedFor) {
  SetLeftFootPose(0.184, /*name_by_pose=*/MarkerLabellerOptions{}.name_by_pose);
  EXPECT_EQ(NamedAt(40), -1);
}

TEST_F(BoneNamingTest, AnOrphanBeyondTheLongestBoneIsNotNamed) {
  labeller_.SetBones({{1, 4}});
  const std::vector<std::pair<int, Eigen::Vector3d>> extra = {{1, {0.0, 0.6, 0.0}}};
  for (int g = 0; g < 30; ++g)
    EXPECT_FALSE(StepUnnamed(g, WithUnnamed(g, extra)).markers[4].position_m) << "group " << g;
}

// Marker 0 measured at x = 0, 0.01 and 0.03 m in groups 0-2 by 3 cameras with reprojection
// error `rms_px`: the velocity measured last (0.02 m per group) counts 0.7 noise-free, 0.5 with
// noise, after the first (0.01).
double PredictedXAtGroup3(double rms_px) {
  MarkerLabeller labeller;
  for (uint64_t g = 0; g < 3; ++g) {
    Frame3D frame;
    frame.sequence = g;
    frame.markers.resize(1);
    frame.markers[0].position_m = Eigen::Vector3d(g == 0 ? 0.0 : g == 1 ? 0.01 : 0.03, 0, 1);
    frame.markers[0].rms_reprojection_px = rms_px;
    frame.markers[0].camera_slots = {0, 1, 2};
    labeller.Update(frame);
  }
  const auto predicted = labeller.Predictions(3, 1);
  return predicted.at(0) ? predicted[0]->x() : NAN;
}

TEST(MarkerLabellerVelocityTest, WithNoiseTheNewestVelocityCountsLess) {
  EXPECT_NEAR(PredictedXAtGroup3(0.02), 0.03 + 0.7 * 0.02 + 0.3 * 0.01, 1e-12);
  EXPECT_NEAR(PredictedXAtGroup3(0.2), 0.03 + 0.5 * 0.02 + 0.5 * 0.01, 1e-12);
}

}  // namespace
}  // namespace mocap
