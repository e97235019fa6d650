// MarkerLabeller::Validate on a marker's first measurement: blobs of a camera that never saw the
// marker, meeting the naming camera's ray by chance, are refused when their fit is much worse
// than the group's other markers' (first_max_noise_ratio). Four cameras 4 m around (0, 0, 1);
// metres, Z up, pixels.
#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "server/reconstruction/group_triangulation.h"
#include "server/reconstruction/marker_labeller.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

// The first group of an auto-labelled take: camera 0 names its points, cameras 1-3 send them
// unlabelled, every centroid 0.2 px noisy (uniform, fixed seed). Marker 3 is hidden from
// cameras 1-3; there, three stray blobs lie near where a point 0.4 m behind it along camera 0's
// ray would be, 0.9 px across the epipolar line to alternate sides: cameras 0-2 fit that ray
// within the inlier bound (1 px) at 0.53 px RMS, where the markers' own four views fit at
// 0.16-0.21 px.
class FirstMeasurementTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cameras_ = testing::FourCamerasAroundTheOrigin();
    for (const auto& camera : cameras_) pointers_.push_back(camera.get());
  }

  static std::vector<Eigen::Vector3d> Markers() {
    const Eigen::Vector3d at(-0.5, 0, 1);
    return {at + Eigen::Vector3d(0, 0, 0.3), at + Eigen::Vector3d(0.1, 0.05, 0),
            at + Eigen::Vector3d(-0.1, 0.05, 0), at + Eigen::Vector3d(0, -0.1, -0.2)};
  }

  Eigen::Vector3d Ghost() const {
    const Eigen::Vector3d m3 = Markers()[3];
    return m3 + 0.4 * (m3 - pointers_[0]->CenterInWorld()).normalized();
  }

  // Where camera `slot` (1-3) has its stray blob: off the ghost's image across camera 0's
  // epipolar line, to alternate sides, so that no point fits all three.
  Eigen::Vector2d StrayPixel(int slot) const {
    const Eigen::Vector3d along = (Ghost() - pointers_[0]->CenterInWorld()).normalized();
    const Eigen::Vector2d ghost_px = *pointers_[slot]->ProjectToPixel(Ghost());
    const Eigen::Vector2d line =
        (*pointers_[slot]->ProjectToPixel(Ghost() + 0.1 * along) - ghost_px).normalized();
    const Eigen::Vector2d across(-line.y(), line.x());
    return ghost_px + (slot % 2 ? 1 : -1) * kStrayOffPx * across;
  }
  static constexpr double kStrayOffPx = 0.9;

  Group FirstGroup() const {
    std::mt19937 rng(7);
    const auto noise_px = [&] {
      return 0.346 * (2.0 * static_cast<double>(rng() % 1001) / 1000 - 1);
    };
    const auto markers = Markers();
    Group group;
    for (int slot = 0; slot < 4; ++slot) {
      View view;
      view.camera_slot = slot;
      for (int m = 0; m < 4; ++m) {
        if (slot > 0 && m == 3) continue;
        const Eigen::Vector2d pixel = *pointers_[slot]->ProjectToPixel(markers[m]);
        const int label = slot == 0 ? m : protocol::kUnlabeled;
        view.frame.points.push_back({label, pixel.x() + noise_px(), pixel.y() + noise_px(), 6});
      }
      if (slot > 0) {
        const Eigen::Vector2d stray = StrayPixel(slot);
        view.frame.points.push_back({protocol::kUnlabeled, stray.x(), stray.y(), 6});
      }
      group.views.push_back(view);
    }
    return group;
  }

  // Relabel, triangulate, validate.
  Frame3D Step(MarkerLabeller* labeller, Group* group) const {
    labeller->Relabel(group, pointers_, 4);
    Frame3D frame = TriangulateGroup(*group, pointers_, 4);
    labeller->Validate(&frame);
    return frame;
  }

  std::vector<std::unique_ptr<Camera>> cameras_;
  std::vector<const Camera*> pointers_;
};

TEST_F(FirstMeasurementTest, StrayBlobsOnTheNamingRayAreRefused) {
  MarkerLabeller labeller;
  Group group = FirstGroup();
  const Frame3D frame = Step(&labeller, &group);
  for (int m = 0; m < 3; ++m) {
    ASSERT_TRUE(frame.markers[m].position_m) << m;
    EXPECT_LT((*frame.markers[m].position_m - Markers()[m]).norm(), 0.01) << m;
  }
  EXPECT_FALSE(frame.markers[3].position_m);
}

TEST_F(FirstMeasurementTest, WithoutTheRuleTheMarkerIsMeasuredOnTheStrayBlobs) {
  MarkerLabellerOptions options;
  options.first_max_noise_ratio = 0;
  MarkerLabeller labeller(options);
  Group group = FirstGroup();
  const Frame3D frame = Step(&labeller, &group);
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_LT((*frame.markers[3].position_m - Ghost()).norm(), 0.02);
  EXPECT_EQ(frame.markers[3].camera_slots.size(), 3u);
}

TEST_F(FirstMeasurementTest, TwoViewsAreNeverRefusedByTheirFit) {
  MarkerLabeller labeller;
  Group group = FirstGroup();
  group.views[1].frame.points.back().marker_index = 3;  // camera 1 names its stray blob too
  for (int slot = 2; slot < 4; ++slot) group.views[slot].frame.points.pop_back();
  const Frame3D frame = Step(&labeller, &group);
  ASSERT_TRUE(frame.markers[3].position_m);
  EXPECT_EQ(frame.markers[3].camera_slots.size(), 2u);
  EXPECT_GT(frame.markers[3].rms_reprojection_px, 0.4);
}

}  // namespace
}  // namespace mocap
