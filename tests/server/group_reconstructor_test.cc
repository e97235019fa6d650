// GroupReconstructor: when Validate drops a track's measurement (it took another marker's blobs),
// the group is labelled again without that track, so the blobs go to their own marker.
// Four cameras 4 m around three markers walking along +X (metres, Z up).
#include "server/reconstruction/group_reconstructor.h"

#include <gtest/gtest.h>

#include <memory>

#include "common/formats/c3d_reader.h"
#include "common/synth/synthetic_view.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

// A; B 15 cm above it (a rigid pair); C 1.8 cm above A: 2.25 px from A in every camera, inside
// A's 2.5 px gate.
std::vector<Eigen::Vector3d> Markers(int g) {
  const Eigen::Vector3d a(-0.5 + 0.01 * g, 0, 1);
  return {a, a + Eigen::Vector3d(0, 0, 0.15), a + Eigen::Vector3d(0, 0, 0.018)};
}

class GroupReconstructorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cameras_ = testing::FourCamerasAroundTheOrigin();
    for (const auto& camera : cameras_) pointers_.push_back(camera.get());
  }
  // Every camera sees the markers in `visible`, labelled as their clients would.
  Group MakeGroup(int g, const std::vector<int>& visible) const {
    const auto markers = Markers(g);
    Group group;
    group.sequence = static_cast<uint64_t>(g);
    for (int slot = 0; slot < 4; ++slot) {
      View view;
      view.camera_slot = slot;
      for (int m : visible) {
        const auto pixel = pointers_[slot]->ProjectToPixel(markers[m]);
        view.frame.points.push_back({m, pixel->x(), pixel->y(), 6.0f});
      }
      group.views.push_back(view);
    }
    return group;
  }
  // C is lost (hidden for 8 groups), then A is hidden while C is back: A's prediction takes C's
  // blobs; A at C's place breaks the A-B distance and is dropped.
  Frame3D RunUntilTheWrongClaim(GroupReconstructor* reconstructor) const {
    for (int g = 0; g < 40; ++g) reconstructor->Reconstruct(MakeGroup(g, {0, 1, 2}), pointers_, 3);
    for (int g = 40; g < 47; ++g) reconstructor->Reconstruct(MakeGroup(g, {0, 1}), pointers_, 3);
    return reconstructor->Reconstruct(MakeGroup(47, {1, 2}), pointers_, 3);
  }

  std::vector<std::unique_ptr<Camera>> cameras_;
  std::vector<const Camera*> pointers_;
};

TEST_F(GroupReconstructorTest, BlobsOfADroppedTrackGoToTheirOwnMarker) {
  GroupReconstructor reconstructor;
  const Frame3D frame = RunUntilTheWrongClaim(&reconstructor);
  EXPECT_FALSE(frame.markers[0].position_m);  // hidden
  ASSERT_TRUE(frame.markers[1].position_m);
  ASSERT_TRUE(frame.markers[2].position_m);  // re-acquired from the blobs A had taken
  EXPECT_LT((*frame.markers[2].position_m - Markers(47)[2]).norm(), 1e-6);
}

TEST_F(GroupReconstructorTest, WithoutTheSecondPassTheBlobsAreLost) {
  GroupReconstructorOptions options;
  options.relabel_after_rejection = false;
  GroupReconstructor reconstructor(options);
  const Frame3D frame = RunUntilTheWrongClaim(&reconstructor);
  EXPECT_FALSE(frame.markers[0].position_m);  // dropped by Validate
  EXPECT_FALSE(frame.markers[2].position_m);  // its blobs were A's this group
}

// D, a marker never measured, appears 3 cm from A at group 20: clean in cameras 0 (named D by
// its client) and 1 (sent unlabelled), merged with A in cameras 2 and 3 (one blob at their
// midpoint, twice a marker's area, sent as merged, as a 2D tracker that saw them touch sends it).
// Two clean cameras alone are too few to name it (min_views_to_name 3); the merged blobs, where
// D is where the blob's centroid and A's prediction put it, confirm it.
class MergedSupportTest : public GroupReconstructorTest {
 protected:
  static Eigen::Vector3d D(int g) { return Markers(g)[0] + Eigen::Vector3d(0, 0.03, 0.01); }
  Group MakeMergedGroup(int g) const {
    Group group = MakeGroup(g, {0, 1});
    for (int slot = 0; slot < 2; ++slot) {
      const auto d_pixel = pointers_[slot]->ProjectToPixel(D(g));
      group.views[slot].frame.points.push_back(
          {slot == 0 ? 2 : protocol::kUnlabeled, d_pixel->x(), d_pixel->y(), 6.0f});
    }
    for (int slot = 2; slot < 4; ++slot) {
      protocol::Point2D& a = group.views[slot].frame.points.front();
      const Eigen::Vector2d mid =
          0.5 * (Eigen::Vector2d(a.x, a.y) + *pointers_[slot]->ProjectToPixel(D(g)));
      a = {protocol::kMerged, mid.x(), mid.y(), 12.0f};
    }
    return group;
  }
  // How many of groups 20-29 have D within 0.1 mm of where it is.
  int GroupsWithD(GroupReconstructor* reconstructor) const {
    for (int g = 0; g < 20; ++g) reconstructor->Reconstruct(MakeGroup(g, {0, 1}), pointers_, 3);
    int found = 0;
    for (int g = 20; g < 30; ++g) {
      const Frame3D frame = reconstructor->Reconstruct(MakeMergedGroup(g), pointers_, 3);
      found += frame.markers[2].position_m && (*frame.markers[2].position_m - D(g)).norm() < 1e-4;
    }
    return found;
  }
};

TEST_F(MergedSupportTest, MergedBlobsConfirmAMarkerNamedByOneCamera) {
  GroupReconstructor reconstructor;
  EXPECT_EQ(GroupsWithD(&reconstructor), 10);
}

TEST_F(MergedSupportTest, WithoutThemTwoCleanCamerasAreTooFew) {
  GroupReconstructorOptions options;
  options.labeller.merged_support = false;
  GroupReconstructor reconstructor(options);
  EXPECT_EQ(GroupsWithD(&reconstructor), 0);
}

// A client flags A's blob merged in cameras 2 and 3 (a 2D track of a marker hidden there found
// A's blob in its search). With only A and B in the set and both live, nothing else can be in
// it: A is measured from all four cameras. Once B is lost (hidden everywhere longer than it
// coasts), B could be in A's blob: the flag is trusted again and A comes from cameras 0 and 1.
class ClientMergedTest : public GroupReconstructorTest {
 protected:
  Group FlaggedGroup(int g, const std::vector<int>& visible) const {
    Group group = MakeGroup(g, visible);
    for (int slot = 2; slot < 4; ++slot)
      group.views[slot].frame.points.front().marker_index = protocol::kMerged;
    return group;
  }
  // A's camera count at group 25 (B live) and at group 45 (B lost since group 30).
  std::pair<size_t, size_t> CamerasOfA(GroupReconstructor* reconstructor) const {
    for (int g = 0; g < 20; ++g) reconstructor->Reconstruct(MakeGroup(g, {0, 1}), pointers_, 2);
    size_t with_b_live = 0, with_b_lost = 0;
    for (int g = 20; g < 46; ++g) {
      const std::vector<int> visible = g < 30 ? std::vector<int>{0, 1} : std::vector<int>{0};
      const Frame3D frame = reconstructor->Reconstruct(FlaggedGroup(g, visible), pointers_, 2);
      if (g == 25) with_b_live = frame.markers[0].camera_slots.size();
      if (g == 45) with_b_lost = frame.markers[0].camera_slots.size();
    }
    return {with_b_live, with_b_lost};
  }
};

TEST_F(ClientMergedTest, AFlagWithNobodyElseThereIsIgnored) {
  GroupReconstructor reconstructor;
  EXPECT_EQ(CamerasOfA(&reconstructor), std::make_pair(size_t{4}, size_t{2}));
}

TEST_F(ClientMergedTest, AMarkerLostForLongerThanItIsExtrapolatedCouldBeInAnyBlob) {
  // B hidden from group 30 on: at group 70 it has been lost for 40 groups, past the 30 its
  // path is extrapolated. Nothing says where it is, so the flag on A's blob is trusted.
  GroupReconstructor reconstructor;
  for (int g = 0; g < 20; ++g) reconstructor.Reconstruct(MakeGroup(g, {0, 1}), pointers_, 2);
  for (int g = 20; g < 30; ++g) reconstructor.Reconstruct(FlaggedGroup(g, {0, 1}), pointers_, 2);
  for (int g = 30; g < 70; ++g) reconstructor.Reconstruct(FlaggedGroup(g, {0}), pointers_, 2);
  const Frame3D frame = reconstructor.Reconstruct(FlaggedGroup(70, {0}), pointers_, 2);
  ASSERT_TRUE(frame.markers[0].position_m);
  EXPECT_EQ(frame.markers[0].camera_slots.size(), 2u);
}

TEST_F(ClientMergedTest, TrustingEveryFlagLosesTwoCameras) {
  GroupReconstructorOptions options;
  options.labeller.client_merged_needs_lost_marker = false;
  GroupReconstructor reconstructor(options);
  EXPECT_EQ(CamerasOfA(&reconstructor), std::make_pair(size_t{2}, size_t{2}));
}

// The CMU walk's first 120 frames through five cameras on a 6 m circle, 0.2 px noise and 20%
// dropout, every marker labelled (discs that touch stay two points here). Reconstructed once with
// the views in slot order and once with the slots rotated and the views reversed, as another
// connection and arrival order would give them: the same result (before the views were sorted by
// camera id, a live auto-labelled run of the demo at seed 31 lost 7 or 211 samples seen apart
// depending on the order the clients connected in).
TEST(GroupReconstructorOrder, TheResultDoesNotDependOnTheOrderOfTheViews) {
  const auto take = ReadC3dFile(MOCAP_SOURCE_DIR "/data/takes/07_01.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  const MarkerTake walk = TakeToWorldMetres(*take);
  const Eigen::Vector3d target(walk.positions[0][0].x(), walk.positions[0][0].y(), 1.0);
  std::vector<Camera> cameras;
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * M_PI * k / 5;
    cameras.push_back(testing::LookAtCamera(
        target + Eigen::Vector3d(6 * std::cos(a), 6 * std::sin(a), 1.0), target, 457));
  }
  const int markers = walk.marker_count();
  const auto run = [&](bool reordered) {
    std::vector<const Camera*> by_slot(5);
    for (int k = 0; k < 5; ++k) by_slot[reordered ? (k + 2) % 5 : k] = &cameras[k];
    GroupReconstructor reconstructor;
    std::vector<Frame3D> frames;
    for (int f = 0; f < 120; ++f) {
      Group group;
      group.sequence = static_cast<uint64_t>(f);
      for (int k = 0; k < 5; ++k) {
        SyntheticViewOptions options;
        options.noise_px = 0.2;
        options.dropout = 0.2;
        options.seed = static_cast<uint64_t>(k + 1);
        View view;
        view.camera_slot = reordered ? (k + 2) % 5 : k;
        view.frame.camera_id = static_cast<uint32_t>(k);
        const auto seen = ObserveSyntheticFrame(cameras[k], walk.positions[f], f, options);
        for (int m = 0; m < markers; ++m) {
          if (!seen[m].drawn) continue;
          const float area = static_cast<float>(M_PI * std::pow(seen[m].radius_px + 0.5, 2));
          view.frame.points.push_back({m, seen[m].drawn_pixel.x(), seen[m].drawn_pixel.y(), area});
        }
        group.views.push_back(view);
      }
      if (reordered) std::reverse(group.views.begin(), group.views.end());
      frames.push_back(reconstructor.Reconstruct(group, by_slot, markers));
    }
    return frames;
  };
  const auto in_order = run(false), reordered = run(true);
  int measured = 0;
  for (int f = 0; f < 120; ++f) {
    for (int m = 0; m < markers; ++m) {
      const auto& a = in_order[f].markers[m].position_m;
      const auto& b = reordered[f].markers[m].position_m;
      ASSERT_EQ(a.has_value(), b.has_value()) << "frame " << f << " marker " << m;
      if (!a) continue;
      ++measured;
      EXPECT_LT((*a - *b).norm(), 1e-9) << "frame " << f << " marker " << m;
    }
  }
  EXPECT_GT(measured, 120 * markers * 3 / 4);
}

// The latency is measured from the group's latest view and the take's time is its earliest,
// whichever order the views arrive in and the labeller sorts them into (by camera id): camera 1
// captured last here and camera 2 first, and they arrived in another order still.
TEST(GroupReconstructorOrder, TheGroupsTimesAreThoseOfItsEarliestAndLatestViews) {
  std::vector<Camera> cameras;
  for (int k = 0; k < 3; ++k) {
    const double a = 2 * M_PI * k / 3;
    cameras.push_back(testing::LookAtCamera({6 * std::cos(a), 6 * std::sin(a), 2},
                                            Eigen::Vector3d(0, 0, 1), 457));
  }
  const std::vector<const Camera*> by_slot = {&cameras[0], &cameras[1], &cameras[2]};
  Group group;
  group.sequence = 7;
  for (const auto& [id, t_ns] : {std::pair{1, 300}, std::pair{2, 100}, std::pair{0, 200}}) {
    View view;
    view.camera_slot = id;
    view.frame.camera_id = static_cast<uint32_t>(id);
    view.capture_server_t_ns = t_ns;
    const auto pixel = cameras[id].ProjectToPixel(Eigen::Vector3d(0, 0, 1));
    ASSERT_TRUE(pixel.has_value());
    view.frame.points.push_back({0, pixel->x(), pixel->y(), 4.0f});
    group.views.push_back(view);
  }
  GroupReconstructor reconstructor;
  const Frame3D frame = reconstructor.Reconstruct(group, by_slot, 1);
  EXPECT_EQ(frame.t_ns, 100);
  EXPECT_EQ(frame.last_view_t_ns, 300);
  EXPECT_EQ(frame.views, 3);
}

}  // namespace
}  // namespace mocap
