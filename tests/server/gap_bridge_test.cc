// Short gaps bridged from the groups' own 2D points (server/export/gap_bridge.h): four cameras
// 4 m from the volume's centre, two markers, marker 0 missing from the rows in a gap while the
// cameras' points are there.
#include "server/export/gap_bridge.h"

#include <gtest/gtest.h>

#include "common/formats/marker_take.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

constexpr size_t kGroups = 12;

// Marker 0 moves 1 cm per group along x; marker 1 follows it 0.3 m away along y.
Eigen::Vector3d At(size_t m, size_t g) {
  return Eigen::Vector3d(0.1 + 0.01 * static_cast<double>(g), 0.3 * static_cast<double>(m), 1);
}

class GapBridgeTest : public ::testing::Test {
 protected:
  GapBridgeTest() : cameras_(testing::FourCamerasAroundTheOrigin()) {
    for (size_t g = 0; g < kGroups; ++g) rows_.push_back({At(0, g), At(1, g)});
    rms_px_.assign(kGroups, {0.05f, 0.05f});
    points_.assign(kGroups, std::vector<std::vector<Eigen::Vector3d>>(cameras_.size()));
    for (size_t g = 0; g < kGroups; ++g)
      for (size_t c = 0; c < cameras_.size(); ++c) points_[g][c] = {At(0, g), At(1, g)};
  }
  void Remove(size_t from, size_t to, size_t m = 0) {
    for (size_t g = from; g < to; ++g) rows_[g][m] = MarkerTake::Missing();
  }
  GroupViewsFn Views() {
    return [this](size_t g) -> StatusOr<std::vector<BridgeView>> {
      ++reads_;
      std::vector<BridgeView> views;
      for (size_t c = 0; c < cameras_.size(); ++c) {
        BridgeView view{cameras_[c].get(), {}, {}, static_cast<int>(c)};
        for (const Eigen::Vector3d& p : points_[g][c]) {
          view.points_px.push_back(*cameras_[c]->ProjectToPixel(p));
          view.area_px.push_back(LoneAreaPx(*cameras_[c], p));
        }
        if (c == 0 && merged_px_) {
          view.points_px.push_back(*merged_px_);
          view.area_px.push_back(2 * LoneAreaPx(*cameras_[c], At(0, g)));
        }
        if (c == 0 && g == 5 && !view.area_px.empty()) view.area_px.front() *= camera0_area_scale_;
        views.push_back(view);
      }
      return views;
    };
  }
  // A lone 25 mm marker's blob at p (GapBridgeOptions' model: its disc, the edge 0.5 px wider).
  static float LoneAreaPx(const Camera& camera, const Eigen::Vector3d& p) {
    const double r_px = 0.0125 * camera.intrinsics.fx / camera.PointInCam(p).z() + 0.5;
    return static_cast<float>(3.14159265358979323846 * r_px * r_px);
  }
  // Marker 2, 0.6 m from marker 0, measured by every camera in every group.
  void AddMarker2() {
    for (size_t g = 0; g < kGroups; ++g) {
      rows_[g].push_back(At(2, g));
      rms_px_[g].push_back(0.05f);
      for (auto& camera : points_[g]) camera.push_back(At(2, g));
    }
  }
  // Every measured marker seen by every camera.
  CameraMasks AllCameras() const {
    CameraMasks masks(kGroups);
    for (size_t g = 0; g < kGroups; ++g) masks[g].assign(rows_[g].size(), 0b1111);
    return masks;
  }
  int Bridge(const CameraMasks& masks) {
    auto count = BridgeShortGaps(&rows_, rms_px_, masks, Views(), &bridged_);
    EXPECT_TRUE(count.ok()) << count.error();
    return count.ok() ? *count : -1;
  }
  // Group 5: marker 1 moved behind marker 0 on camera 0's ray, `beside_px` beside it, measured
  // by cameras 1-3 and hidden from camera 0, whose point is marker 0's, `toward_px` toward
  // marker 1's projection; camera 1 also sees marker 0, cameras 2 and 3 only marker 1.
  void HideMarker1BesideMarker0FromCamera0(double beside_px, double toward_px) {
    Remove(5, 6);
    AddMarker2();
    const Camera& camera0 = *cameras_[0];
    const Eigen::Vector3d hidden = BehindMarker0OnCamera0(beside_px);
    rows_[5][1] = hidden;
    const Eigen::Vector3d ray = (At(0, 5) - camera0.CenterInWorld()).normalized();
    const Eigen::Vector3d toward = (hidden - At(0, 5) - (hidden - At(0, 5)).dot(ray) * ray);
    const double metres_per_px =
        (At(0, 5) - camera0.CenterInWorld()).norm() / camera0.intrinsics.fx;
    points_[5][0] = {At(0, 5) + toward.normalized() * toward_px * metres_per_px, At(2, 5)};
    points_[5][1] = {At(0, 5), hidden, At(2, 5)};
    points_[5][2] = points_[5][3] = {hidden, At(2, 5)};
  }
  // A point 5 cm behind marker 0 (group 5) on camera 0's ray, then `px` pixels sideways there.
  Eigen::Vector3d BehindMarker0OnCamera0(double px) const {
    const Camera& camera0 = *cameras_[0];
    const Eigen::Vector3d ray = (At(0, 5) - camera0.CenterInWorld()).normalized();
    const Eigen::Vector3d sideways = ray.cross(Eigen::Vector3d::UnitZ()).normalized();
    const double metres_per_px =
        (At(0, 5) - camera0.CenterInWorld()).norm() / camera0.intrinsics.fx;
    return At(0, 5) + 0.05 * ray + px * metres_per_px * sideways;
  }
  int Bridge() {
    auto count = BridgeShortGaps(&rows_, rms_px_, {}, Views(), &bridged_);
    EXPECT_TRUE(count.ok()) << count.error();
    return count.ok() ? *count : -1;
  }

  std::vector<std::unique_ptr<Camera>> cameras_;
  PassRows rows_;
  std::vector<std::vector<float>> rms_px_;
  std::vector<std::vector<std::vector<Eigen::Vector3d>>> points_;  // [group][camera]: drawn
  std::optional<Eigen::Vector2d> merged_px_;  // one more point of camera 0, every group
  double camera0_area_scale_ = 1;             // camera 0's first point in group 5
  std::vector<std::vector<bool>> bridged_;
  int reads_ = 0;
};

TEST_F(GapBridgeTest, TheGapsPathFollowsAConstantVelocity) {
  Remove(4, 7);
  const auto gaps = FindShortGaps(rows_, 4);
  ASSERT_EQ(gaps.size(), 3u);
  for (size_t i = 0; i < gaps.size(); ++i) {
    EXPECT_EQ(gaps[i].group, 4 + i);
    EXPECT_EQ(gaps[i].marker, 0u);
    EXPECT_LT((gaps[i].path_m - At(0, 4 + i)).norm(), 1e-12);
  }
}

TEST_F(GapBridgeTest, OnlyShortGapsBetweenTwoMeasurements) {
  Remove(0, 2);     // the take's start: nothing before it
  Remove(3, 8, 1);  // 5 groups: longer than 4
  Remove(11, 12);   // the take's end
  EXPECT_TRUE(FindShortGaps(rows_, 4).empty());
  EXPECT_EQ(FindShortGaps(rows_, 5).size(), 5u);
}

TEST_F(GapBridgeTest, TheMarkersOwnPointsBridgeItsGap) {
  Remove(4, 6);
  EXPECT_EQ(Bridge(), 2);
  EXPECT_EQ(reads_, 2);  // only the groups with a gap are read
  for (size_t g = 4; g < 6; ++g) {
    EXPECT_TRUE(bridged_[g][0]);
    EXPECT_LT((rows_[g][0] - At(0, g)).norm(), 1e-9) << "group " << g;
  }
  EXPECT_FALSE(bridged_[3][0]);
  EXPECT_FALSE(bridged_[4][1]);
}

TEST_F(GapBridgeTest, AMarkerNoCameraSeesStaysMissing) {
  Remove(5, 6);
  for (auto& camera : points_[5]) camera = {At(1, 5)};
  EXPECT_EQ(Bridge(), 0);
  EXPECT_FALSE(std::isfinite(rows_[5][0].x()));
}

TEST_F(GapBridgeTest, OneCameraIsNotEnough) {
  Remove(5, 6);
  for (size_t c = 1; c < cameras_.size(); ++c) points_[5][c] = {At(1, 5)};
  EXPECT_EQ(Bridge(), 0);
}

// Camera 0 sees markers 0 and 1 as one merged blob in group 5: marker 1 sits behind marker 0 on
// camera 0's ray, 0.7 px beside it, and the blob's centroid 0.2 px from marker 0 toward it. The
// centroid is within the search radius of marker 0's path, but marker 1 projects 0.5 px from
// it: it is nobody's (used, it would pull marker 0 off). The other cameras see both apart.
TEST_F(GapBridgeTest, AMergedBlobIsNotTheMarkers) {
  Remove(5, 6);
  const Camera& camera0 = *cameras_[0];
  const Eigen::Vector3d neighbour = BehindMarker0OnCamera0(0.7);
  rows_[5][1] = neighbour;
  for (size_t c = 1; c < cameras_.size(); ++c) points_[5][c] = {At(0, 5), neighbour};
  const Eigen::Vector2d marker_px = *camera0.ProjectToPixel(At(0, 5));
  const Eigen::Vector2d neighbour_px = *camera0.ProjectToPixel(neighbour);
  ASSERT_NEAR((neighbour_px - marker_px).norm(), 0.7, 0.05);
  points_[5][0] = {};
  merged_px_ = marker_px + 0.2 * (neighbour_px - marker_px).normalized();
  EXPECT_EQ(Bridge(), 1);
  EXPECT_LT((rows_[5][0] - At(0, 5)).norm(), 1e-9);
}

// Marker 1, measured by the other cameras, is hidden from camera 0 in group 5 and projects
// there 0.3 px from marker 0, whose blob camera 0 sees: the blob is near both, so it counts for
// marker 0 (off its projection by 0.3 px at most) with two cameras that see marker 0 alone.
TEST_F(GapBridgeTest, ABlobNearTwoMarkersProjectionsAddsToTwoViewsOfTheMarkerAlone) {
  Remove(5, 6);
  const Eigen::Vector3d hidden = BehindMarker0OnCamera0(0.3);
  rows_[5][1] = hidden;
  points_[5][0] = {At(0, 5)};
  points_[5][1] = points_[5][2] = {At(0, 5), hidden};
  points_[5][3] = {hidden};
  EXPECT_EQ(Bridge(), 1);
  EXPECT_LT((rows_[5][0] - At(0, 5)).norm(), 1e-9);
}

// The same blob with only one other camera seeing marker 0 is not enough: it could be marker
// 1's alone. Here it is: marker 0 is hidden from camera 0, and a bridge would be invented.
TEST_F(GapBridgeTest, ABlobNearTwoMarkersProjectionsCannotMakeTheSecondView) {
  Remove(5, 6);
  const Eigen::Vector3d hidden = BehindMarker0OnCamera0(0.3);
  rows_[5][1] = hidden;
  points_[5][0] = {hidden};
  points_[5][1] = {At(0, 5), hidden};
  points_[5][2] = points_[5][3] = {hidden};
  EXPECT_EQ(Bridge(), 0);
  EXPECT_FALSE(std::isfinite(rows_[5][0].x()));
}

// Marker 1 projects 0.7 px from marker 0 in camera 0, and camera 0's point is 0.08 px from marker
// 0 toward it: near enough to both to be either's, so with nothing known of marker 1's cameras
// the point is nobody's. Marker 1's measurement left camera 0 out (hidden there), and the
// point's blob is a lone marker's size: it is marker 0's, its second view.
TEST_F(GapBridgeTest, APointNearAMarkerItsCamerasLeftOutIsTheMarkersWhenLoneSized) {
  HideMarker1BesideMarker0FromCamera0(0.7, 0.08);
  CameraMasks masks = AllCameras();
  EXPECT_EQ(Bridge(masks), 0);  // every camera counted as seeing marker 1
  masks[5][1] = 0b1110;
  EXPECT_EQ(Bridge(masks), 1);
  EXPECT_TRUE(bridged_[5][0]);
  EXPECT_LT((rows_[5][0] - At(0, 5)).norm(), 0.001);
}

// The same with the blob twice a lone marker's size: marker 1 is merged into it there (the
// labeller measures neither on a merged blob), and its centroid would pull marker 0 off.
TEST_F(GapBridgeTest, AMergedSizedBlobNearAMarkerItsCamerasLeftOutIsNotTaken) {
  HideMarker1BesideMarker0FromCamera0(0.7, 0.08);
  camera0_area_scale_ = 2;
  CameraMasks masks = AllCameras();
  masks[5][1] = 0b1110;
  EXPECT_EQ(Bridge(masks), 0);
  EXPECT_FALSE(std::isfinite(rows_[5][0].x()));
}

// Nearer marker 1's projection than marker 0's path, the point is marker 1's more than marker
// 0's, whatever its size or marker 1's cameras.
TEST_F(GapBridgeTest, APointNearerAMarkerItsCamerasLeftOutIsNotTaken) {
  HideMarker1BesideMarker0FromCamera0(0.12, 0.1);
  CameraMasks masks = AllCameras();
  masks[5][1] = 0b1110;
  EXPECT_EQ(Bridge(masks), 0);
}

TEST_F(GapBridgeTest, ATriangulationFarFromThePathIsRefused) {
  Remove(5, 6);
  const Eigen::Vector3d elsewhere = At(0, 5) + Eigen::Vector3d(0, 0, 0.015);
  for (auto& camera : points_[5]) camera = {elsewhere, At(1, 5)};
  EXPECT_EQ(Bridge(), 0);
  GapBridgeOptions wider;
  wider.search_radius_px = 4;
  wider.min_offset_m = 0.02;
  wider.max_offset_m = 0.02;
  auto count = BridgeShortGaps(&rows_, rms_px_, {}, Views(), &bridged_, wider);
  ASSERT_TRUE(count.ok());
  EXPECT_EQ(*count, 1);  // the same points within the wider bounds
}

TEST_F(GapBridgeTest, AGroupThatCannotBeReadIsAnErrorAndTheRowsStand) {
  Remove(5, 6);
  const PassRows before = rows_;
  auto count = BridgeShortGaps(
      &rows_, rms_px_, {},
      [](size_t) -> StatusOr<std::vector<BridgeView>> { return Error{"group 5 at byte 9: torn"}; },
      &bridged_);
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.error().find("byte 9"), std::string::npos);
  EXPECT_FALSE(std::isfinite(rows_[5][0].x()));
  EXPECT_EQ(rows_[4][0], before[4][0]);
}

}  // namespace
}  // namespace mocap
