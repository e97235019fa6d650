// Face tracking in process: per-marker CamShift against a synthetic moving head, the nose as
// origin, head compensation from rigid_ markers, lost markers, the marker file parser.
#include <gtest/gtest.h>

#include <iostream>
#include <sstream>

#include "client/face/face_markers.h"
#include "client/face/face_take.h"
#include "client/face/face_tracker.h"
#include "client/face/head_compensation.h"
#include "tests/client/face_scene.h"

namespace mocap {
namespace {

using testing::FaceScene;

std::vector<FaceMarker> SceneMarkers(const FaceScene& scene) {
  StatusOr<std::vector<FaceMarker>> markers = ParseFaceMarkers(scene.MarkersYaml(), "scene");
  EXPECT_TRUE(markers.ok()) << markers.error();
  return *markers;
}

// Relative-to-nose truth, x right, y up.
cv::Point2d Relative(cv::Point2d p, cv::Point2d nose) { return {p.x - nose.x, nose.y - p.y}; }

TEST(FaceTracker, PositionsRelativeToTheNoseWithinOnePixelOnAMovingHead) {
  const FaceScene scene;
  const std::vector<FaceMarker> markers = SceneMarkers(scene);
  FaceTracker tracker;
  ASSERT_TRUE(tracker.Init(scene.Render(0), markers).ok());
  double worst_px = 0;
  for (int f = 0; f < scene.period_frames; ++f) {
    const auto relative = RelativeToNose(tracker.Track(scene.Render(f)), 1.0);
    for (int m = 0; m < tracker.marker_count(); ++m) {
      ASSERT_TRUE(relative[m].has_value()) << "frame " << f << " marker " << markers[m].name;
      const cv::Point2d truth = Relative(scene.Truth(f, m), scene.Truth(f, 0));
      worst_px = std::max(worst_px, cv::norm(cv::Point2d(*relative[m]) - truth));
    }
  }
  EXPECT_LT(worst_px, 1.0);
  std::cout << "worst error relative to the nose: " << worst_px << " px\n";
}

TEST(FaceTracker, ScaleMultipliesPositionsAndYIsUp) {
  const std::vector<std::optional<cv::Point2f>> image = {cv::Point2f(100, 100),
                                                         cv::Point2f(110, 80), std::nullopt};
  const auto relative = RelativeToNose(image, 0.5);
  EXPECT_FLOAT_EQ(relative[0]->x, 0);
  EXPECT_FLOAT_EQ(relative[1]->x, 5);
  EXPECT_FLOAT_EQ(relative[1]->y, 10);
  EXPECT_FALSE(relative[2].has_value());
  EXPECT_FALSE(RelativeToNose({std::nullopt, cv::Point2f(1, 1)}, 1)[1].has_value());
}

TEST(HeadCompensation, RemovesAKnownHeadRotationWithinOnePixel) {
  const FaceScene scene;  // rotation up to 0.15 rad, translation 20 px, scale 5 %
  const std::vector<FaceMarker> markers = SceneMarkers(scene);
  HeadCompensation head(markers);
  ASSERT_TRUE(head.Enabled());
  EXPECT_EQ(head.rigid_count(), 3);
  FaceTracker tracker;
  ASSERT_TRUE(tracker.Init(scene.Render(0), markers).ok());
  double worst_px = 0, worst_uncompensated_px = 0;
  for (int f = 0; f < scene.period_frames; ++f) {
    const auto image = tracker.Track(scene.Render(f));
    const auto compensated = RelativeToNose(head.Compensate(image), 1.0);
    const auto raw = RelativeToNose(image, 1.0);
    for (int m = 0; m < tracker.marker_count(); ++m) {
      // Expression only: the marker in the head frame, relative to the nose, y up.
      const cv::Point2d truth = Relative(scene.InHead(f, m), scene.InHead(f, 0));
      ASSERT_TRUE(compensated[m].has_value());
      worst_px = std::max(worst_px, cv::norm(cv::Point2d(*compensated[m]) - truth));
      worst_uncompensated_px =
          std::max(worst_uncompensated_px, cv::norm(cv::Point2d(*raw[m]) - truth));
    }
  }
  EXPECT_LT(worst_px, 1.0);
  EXPECT_GT(worst_uncompensated_px, 10.0);  // the head motion is really there
  std::cout << "worst error after head compensation: " << worst_px
            << " px (without: " << worst_uncompensated_px << " px)\n";
}

TEST(HeadCompensation, OffWithFewerThanThreeRigidMarkers) {
  StatusOr<std::vector<FaceMarker>> markers = ParseFaceMarkers(
      "markers: [{name: nose, x: 1, y: 1}, {name: a, x: 5, y: 5, rigid: 1}, "
      "{name: rigid_b, x: 9, y: 9}]",
      "m.yaml");
  ASSERT_TRUE(markers.ok()) << markers.error();
  EXPECT_FALSE((*markers)[0].rigid);
  EXPECT_TRUE((*markers)[1].rigid);
  EXPECT_TRUE((*markers)[2].rigid);
  HeadCompensation head(*markers);
  EXPECT_FALSE(head.Enabled());
  const std::vector<std::optional<cv::Point2f>> image = {cv::Point2f(3, 4), std::nullopt,
                                                         cv::Point2f(7, 8)};
  const auto out = head.Compensate(image);
  EXPECT_EQ(out[0]->x, 3);
  EXPECT_FALSE(out[1].has_value());
}

TEST(FaceTracker, AMarkerLeavingTheFrameIsLost) {
  FaceScene scene;
  scene.translation_amplitude_px = 0;
  scene.rotation_amplitude_rad = 0;
  scene.scale_amplitude = 0;
  // The chin moves 300 px down at the quarter period (at most 8 px a frame): out of the frame.
  scene.period_frames = 240;
  scene.markers[4].expression_amplitude_px = {0, 300};
  const std::vector<FaceMarker> markers = SceneMarkers(scene);
  FaceTracker tracker;
  ASSERT_TRUE(tracker.Init(scene.Render(0), markers).ok());
  bool lost_when_out = false;
  for (int f = 0; f <= scene.period_frames / 4; ++f) {
    const auto image = tracker.Track(scene.Render(f));
    const double chin_y = scene.Truth(f, 4).y;
    if (chin_y < scene.height - scene.radius_px - 1) {
      EXPECT_TRUE(image[4].has_value()) << "frame " << f;
    }
    if (chin_y > scene.height + scene.radius_px) {
      EXPECT_FALSE(image[4].has_value()) << "frame " << f;
      lost_when_out = true;
    }
    EXPECT_TRUE(image[0].has_value());
  }
  EXPECT_TRUE(lost_when_out);
}

TEST(FaceTracker, InitRejectsAGreySpotAndAWindowOutsideTheFrame) {
  const cv::Mat grey(100, 100, CV_8UC3, cv::Scalar(128, 128, 128));
  FaceTracker tracker;
  const Status grey_spot = tracker.Init(grey, {{"nose", {50, 50}, false}});
  ASSERT_FALSE(grey_spot.ok());
  EXPECT_NE(grey_spot.error().find("'nose'"), std::string::npos) << grey_spot.error();
  EXPECT_FALSE(tracker.Init(grey, {{"nose", {1, 50}, false}}).ok());
}

TEST(FaceMarkers, RejectsBadFiles) {
  EXPECT_FALSE(ParseFaceMarkers("markers: 3", "f.yaml").ok());
  EXPECT_FALSE(ParseFaceMarkers("nothing: []", "f.yaml").ok());
  EXPECT_FALSE(ParseFaceMarkers("markers: [{name: a, x: 1}]", "f.yaml").ok());
  const auto duplicate =
      ParseFaceMarkers("markers: [{name: a, x: 1, y: 2}, {name: a, x: 3, y: 4}]", "f.yaml");
  ASSERT_FALSE(duplicate.ok());
  EXPECT_NE(duplicate.error().find("f.yaml: markers[1]"), std::string::npos) << duplicate.error();
  std::string many = "markers: [";
  for (int i = 0; i <= kMaxFaceMarkers; ++i) {
    many += (i ? ", " : "") + std::string("{name: m") + std::to_string(i) + ", x: 1, y: 1}";
  }
  EXPECT_FALSE(ParseFaceMarkers(many + "]", "f.yaml").ok());
}

TEST(FaceTake, CsvHasEmptyCellsWhereLostAndBvhKeepsTheLastPosition) {
  FaceTake take;
  take.marker_names = {"nose", "chin"};
  take.time_s = {0, 0.04, 0.08};
  take.positions = {{cv::Point2f(0, 0), cv::Point2f(1, -90)},
                    {cv::Point2f(0, 0), std::nullopt},
                    {cv::Point2f(0, 0), cv::Point2f(2, -92)}};
  std::ostringstream csv;
  WriteFaceCsv(csv, take);
  EXPECT_EQ(csv.str(),
            "frame,time_s,nose_x,nose_y,chin_x,chin_y\n"
            "0,0.000000,0.0000,0.0000,1.0000,-90.0000\n"
            "1,0.040000,0.0000,0.0000,,\n"
            "2,0.080000,0.0000,0.0000,2.0000,-92.0000\n");
  const MarkerTake bvh = ToBvhTake(take);
  EXPECT_NEAR(bvh.frame_rate_hz, 25.0, 1e-9);
  ASSERT_EQ(bvh.frame_count(), 3);
  EXPECT_EQ(bvh.positions[1][1], Eigen::Vector3d(1, -90, 0));
}

}  // namespace
}  // namespace mocap
