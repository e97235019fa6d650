// The renderer's plain parts: marker states over time, view names and keys, the HUD line.
#include <gtest/gtest.h>

#include "server/render/snapshot.h"
#include "server/render/viewer_state.h"

namespace mocap {
namespace {

Frame3D FrameWith(std::optional<Eigen::Vector3d> p, double rms_px = 0.3) {
  Frame3D frame;
  Marker3D m;
  m.position_m = p;
  m.rms_reprojection_px = rms_px;
  frame.markers.push_back(m);
  return frame;
}

TEST(MarkerHistory, TrackedLowQualityAndPredictedAtLastVelocity) {
  MarkerHistory history(2.0, 3);
  history.Update(FrameWith(Eigen::Vector3d(0, 0, 1)));
  ASSERT_TRUE(history.markers()[0]);
  EXPECT_EQ(history.markers()[0]->state, MarkerState::kTracked);
  history.Update(FrameWith(Eigen::Vector3d(0.1, 0, 1), 5.0));
  EXPECT_EQ(history.markers()[0]->state, MarkerState::kLowQuality);
  history.Update(FrameWith(std::nullopt));
  ASSERT_TRUE(history.markers()[0]);
  EXPECT_EQ(history.markers()[0]->state, MarkerState::kPredicted);
  EXPECT_NEAR(history.markers()[0]->position_m.x(), 0.2, 1e-12);
  history.Update(FrameWith(std::nullopt));
  EXPECT_NEAR(history.markers()[0]->position_m.x(), 0.3, 1e-12);
  history.Update(FrameWith(std::nullopt));
  history.Update(FrameWith(std::nullopt));  // 4 frames missing > 3: gone
  EXPECT_FALSE(history.markers()[0]);
}

TEST(ViewerState, KeysCycleViewsAndToggle) {
  ViewerState state;
  EXPECT_TRUE(state.view.is_free());
  EXPECT_EQ(state.OnKey('c', 2), ViewerCommand::kNone);
  EXPECT_EQ(state.view.camera_index, 0);
  state.OnKey('C', 2);
  EXPECT_EQ(state.view.camera_index, 1);
  state.OnKey('C', 2);
  EXPECT_TRUE(state.view.is_free());
  state.OnKey('N', 2);
  EXPECT_TRUE(state.show_names);
  state.OnKey('h', 2);
  EXPECT_TRUE(state.show_help);
  EXPECT_EQ(state.OnKey('1', 2), ViewerCommand::kToggleInitMode);
  EXPECT_TRUE(state.init_mode);
  EXPECT_EQ(state.OnKey('2', 2), ViewerCommand::kStartRecording);
  EXPECT_EQ(state.OnKey('3', 2), ViewerCommand::kStopAndExport);
  EXPECT_EQ(state.OnKey(kEscapeKey, 2), ViewerCommand::kQuit);
  ViewerState no_cameras;
  no_cameras.OnKey('C', 0);
  EXPECT_TRUE(no_cameras.view.is_free());
}

TEST(RenderView, FindsCamerasByNameAndListsThemOnError) {
  const std::vector<SceneCamera> cameras = {{"cam0", {}}, {"left", {}}};
  EXPECT_EQ(*FindViewCamera("free", cameras), -1);
  EXPECT_EQ(*FindViewCamera("left", cameras), 1);
  auto bad = FindViewCamera("right", cameras);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error(), "--view right: no such camera (have: free cam0 left)");
}

TEST(RenderView, OrbitCameraLooksAtTheTargetWithZUp) {
  OrbitView orbit;
  const Camera cam = orbit.ToCamera(640, 480);
  const Eigen::Vector2d centre = *cam.ProjectToPixel(orbit.target_m);
  EXPECT_NEAR(centre.x(), 319.5, 1e-9);
  EXPECT_NEAR(centre.y(), 239.5, 1e-9);
  const Eigen::Vector2d above = *cam.ProjectToPixel(orbit.target_m + Eigen::Vector3d(0, 0, 0.5));
  EXPECT_LT(above.y(), centre.y());  // up in the world is up on screen
}

TEST(Snapshot, ParsesSizes) {
  EXPECT_EQ(*ParseSnapshotSize("1280x720"), cv::Size(1280, 720));
  EXPECT_FALSE(ParseSnapshotSize("1280").ok());
  EXPECT_FALSE(ParseSnapshotSize("1280x720x3").ok());
  EXPECT_FALSE(ParseSnapshotSize("8x8").ok());
}

TEST(Snapshot, FrameFromTakeConvertsUnitsAndMissing) {
  MarkerTake take;
  take.marker_names = {"A", "B"};
  take.units = LengthUnit::kMillimetre;
  take.positions = {{Eigen::Vector3d(1000, 2000, 3000), MarkerTake::Missing()}};
  auto frame = FrameFromTake(take, 0);
  ASSERT_TRUE(frame.ok());
  EXPECT_TRUE(frame->markers[0].position_m->isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(frame->markers[1].position_m);
  EXPECT_FALSE(FrameFromTake(take, 1).ok());
}

TEST(Hud, NamesEveryFigure) {
  HudInfo hud;
  hud.fps = 120;
  hud.markers_tracked = 38;
  hud.markers_total = 41;
  hud.latency_ms = 0.42;
  hud.recording = "REC";
  hud.view_name = "cam0";
  EXPECT_EQ(FormatHud(hud),
            "fps 120.0 | markers 38/41 | latency 0.42 ms | REC | view cam0 | H: help");
}

}  // namespace
}  // namespace mocap
