// The OSMesa back-end: markers seen through a calibrated, distorted camera land within 1 px of
// where that camera projects them, bones join the right markers, and snapshots are written.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "server/render/offscreen_renderer.h"
#include "server/render/snapshot.h"
#include "tests/server/render_test_scene.h"

namespace mocap {
namespace {

using testing::ColourCentroid;
using testing::KnownScene;
using testing::Near;

cv::Mat RenderThroughCamera(const Scene& scene) {
  auto renderer = OffscreenRenderer::Create(640, 480);
  EXPECT_TRUE(renderer.ok()) << renderer.error();
  if (!renderer.ok()) return {};
  RenderView view;
  view.camera_index = 0;
  return (*renderer)->Render(scene, view);
}

TEST(OffscreenRender, MarkersLandWithinOnePixelThroughADistortedCamera) {
  const Scene scene = KnownScene();
  const cv::Mat image = RenderThroughCamera(scene);
  ASSERT_EQ(image.cols, 640);
  ASSERT_EQ(image.rows, 480);
  const Camera& cam = scene.cameras[0].camera_m;
  double max_distortion_shift_px = 0;
  for (size_t i = 0; i < scene.markers.size(); ++i) {
    const Eigen::Vector3d p = scene.markers[i]->position_m;
    const Eigen::Vector2d expected = *cam.ProjectToPixel(p);
    const Eigen::Vector3d h = cam.ProjectionMatrix() * p.homogeneous();
    max_distortion_shift_px =
        std::max(max_distortion_shift_px, (h.hnormalized() - expected).norm());
    const auto centroid = ColourCentroid(image, expected, 8, 60, 230, 120);
    ASSERT_TRUE(centroid) << "marker " << i << " not drawn near " << expected.transpose();
    EXPECT_LT((*centroid - expected).norm(), 1.0)
        << "marker " << i << " at " << centroid->transpose() << ", expected "
        << expected.transpose();
  }
  // The scene is only a test of the lens model if ignoring distortion would miss by far.
  EXPECT_GT(max_distortion_shift_px, 5.0);
}

// True when a pixel of the bone colour is within 1 px of `at`.
bool BoneAt(const cv::Mat& image, const Eigen::Vector2d& at) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int x = static_cast<int>(std::lround(at.x())) + dx;
      const int y = static_cast<int>(std::lround(at.y())) + dy;
      if (x >= 0 && y >= 0 && x < image.cols && y < image.rows &&
          Near(image.at<cv::Vec3b>(y, x), 225, 225, 235, 35)) {
        return true;
      }
    }
  }
  return false;
}

TEST(OffscreenRender, BonesAreDrawnBetweenTheRightMarkers) {
  const Scene scene = KnownScene();
  const cv::Mat image = RenderThroughCamera(scene);
  ASSERT_FALSE(image.empty());
  const Camera& cam = scene.cameras[0].camera_m;
  auto along = [&](int a, int b, double t) {
    const Eigen::Vector3d pa = scene.markers[a]->position_m, pb = scene.markers[b]->position_m;
    return *cam.ProjectToPixel(pa + t * (pb - pa));
  };
  for (const Bone& bone : scene.bones) {
    for (double t : {0.25, 0.4, 0.5, 0.6, 0.75}) {
      EXPECT_TRUE(BoneAt(image, along(bone.from, bone.to, t)))
          << "bone " << bone.from << "-" << bone.to << " missing at t=" << t;
    }
  }
  // Pairs with no bone between them: nothing bone-coloured along the way.
  for (const auto& [a, b] : {std::pair{0, 3}, std::pair{2, 4}, std::pair{0, 4}}) {
    for (double t : {0.3, 0.5, 0.7}) {
      EXPECT_FALSE(BoneAt(image, along(a, b, t))) << "unexpected bone " << a << "-" << b;
    }
  }
}

TEST(OffscreenRender, MarkerColourShowsItsState) {
  Scene scene = KnownScene();
  scene.markers[1]->state = MarkerState::kLowQuality;
  scene.markers[2]->state = MarkerState::kPredicted;
  const cv::Mat image = RenderThroughCamera(scene);
  const Camera& cam = scene.cameras[0].camera_m;
  const Eigen::Vector2d low = *cam.ProjectToPixel(scene.markers[1]->position_m);
  const Eigen::Vector2d gap = *cam.ProjectToPixel(scene.markers[2]->position_m);
  EXPECT_TRUE(ColourCentroid(image, low, 8, 255, 60, 60));
  EXPECT_FALSE(ColourCentroid(image, low, 8, 60, 230, 120));
  EXPECT_TRUE(ColourCentroid(image, gap, 8, 255, 165, 30));  // a ring
  EXPECT_FALSE(ColourCentroid(image, gap, 8, 60, 230, 120));
}

TEST(OffscreenRender, FreeViewShowsTheMarkersAndNamesChangeThePicture) {
  Scene scene = KnownScene();
  RenderView view;
  view.orbit = FitOrbitView(scene);
  auto renderer = OffscreenRenderer::Create(480, 360);
  ASSERT_TRUE(renderer.ok()) << renderer.error();
  const cv::Mat plain = (*renderer)->Render(scene, view);
  const Camera free_cam = view.orbit.ToCamera(480, 360);
  for (const auto& m : scene.markers) {
    const auto pixel = free_cam.ProjectToPixel(m->position_m);
    ASSERT_TRUE(pixel);
    EXPECT_TRUE(ColourCentroid(plain, *pixel, 6, 60, 230, 120)) << pixel->transpose();
  }
  scene.show_names = true;
  const cv::Mat named = (*renderer)->Render(scene, view);
  EXPECT_GT(cv::norm(plain, named, cv::NORM_L1), 1000.0);
}

TEST(OffscreenRender, RejectsBadSizes) {
  EXPECT_FALSE(OffscreenRenderer::Create(0, 480).ok());
  EXPECT_FALSE(OffscreenRenderer::Create(640, 100000).ok());
}

TEST(Snapshot, WritesAPngThroughACameraAndNamesUnknownViews) {
  Frame3D frame;
  const Scene scene = KnownScene();
  for (const auto& m : scene.markers) {
    Marker3D marker;
    marker.position_m = m->position_m;
    frame.markers.push_back(marker);
  }
  frame.markers[4].position_m.reset();
  MarkerSet set;
  set.names = scene.marker_names;
  set.bones = scene.bones;
  const std::vector<NamedCamera> rig = {{"cam0", scene.cameras[0].camera_m}};
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "render_snapshot_test.png").string();
  Status written = WriteFrameSnapshot(path, frame, set, rig, "cam0");
  ASSERT_TRUE(written.ok()) << written.error();
  const cv::Mat image = cv::imread(path);
  ASSERT_EQ(image.cols, 640);
  ASSERT_EQ(image.rows, 480);
  const Eigen::Vector2d at = *rig[0].camera.ProjectToPixel(*frame.markers[0].position_m);
  EXPECT_TRUE(ColourCentroid(image, at, 8, 60, 230, 120));
  auto bad = RenderFrameSnapshot(frame, set, rig, "cam9");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("cam9"), std::string::npos);
  EXPECT_NE(bad.error().find("cam0"), std::string::npos);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace mocap
