// From tracker results to Frame2D: name-to-index mapping, which markers are sent, the status line;
// and the --init file parser.
#include <gtest/gtest.h>

#include "client/app/init_file.h"
#include "client/app/label_audit.h"
#include "client/app/streamer.h"

namespace mocap {
namespace {

std::vector<TrackedMarker> ThreeMarkers() {
  std::vector<TrackedMarker> markers(3);
  markers[0].name = "LFHD";
  markers[0].state = TrackState::kTracked;
  markers[0].position_px = {10.5, 20.25};
  markers[0].area_px = 12;
  markers[1].name = "RFHD";
  markers[1].state = TrackState::kMerged;
  markers[2].name = "EXTRA";
  markers[2].state = TrackState::kTracked;
  markers[2].position_px = {30, 40};
  return markers;
}

TEST(MapNamesToServerIndices, UsesTheServersOrderAndUnlabelsUnknownNames) {
  MarkerSet server;
  server.names = {"RFHD", "LFHD"};
  const auto indices = MapNamesToServerIndices(ThreeMarkers(), &server);
  EXPECT_EQ(indices, (std::vector<int32_t>{1, 0, protocol::kUnlabeled}));
  EXPECT_EQ(MapNamesToServerIndices(ThreeMarkers(), nullptr),
            std::vector<int32_t>(3, protocol::kUnlabeled));
}

TEST(MakeFrame2D, SendsTrackedMarkersThenUnclaimedBlobs) {
  Frame frame;
  frame.sequence = 17;
  frame.capture_t_ns = 123456789;
  Blob blob;
  blob.centroid_px = {5, 6};
  blob.area_px = 9;
  const std::vector<Blob> unclaimed = {blob};
  const auto out = MakeFrame2D(4, frame, ThreeMarkers(), {1, 0, protocol::kUnlabeled}, &unclaimed);
  EXPECT_EQ(out.camera_id, 4u);
  EXPECT_EQ(out.sequence, 17u);
  EXPECT_EQ(out.capture_t_ns, 123456789);
  ASSERT_EQ(out.points.size(), 3u);  // the merged marker is not sent
  EXPECT_EQ(out.points[0].marker_index, 1);
  EXPECT_DOUBLE_EQ(out.points[0].x, 10.5);
  EXPECT_DOUBLE_EQ(out.points[0].y, 20.25);
  EXPECT_FLOAT_EQ(out.points[0].area_px, 12);
  EXPECT_EQ(out.points[1].marker_index, protocol::kUnlabeled);
  EXPECT_EQ(out.points[2].marker_index, protocol::kUnlabeled);
  EXPECT_DOUBLE_EQ(out.points[2].x, 5);
  EXPECT_EQ(MakeFrame2D(4, frame, ThreeMarkers(), {}, nullptr).points.size(), 2u);
  Blob merged_blob;
  merged_blob.centroid_px = {7, 8};
  merged_blob.area_px = 15;
  const std::vector<Blob> merged = {merged_blob};
  const auto with_merged = MakeFrame2D(4, frame, ThreeMarkers(), {1, 0, 2}, &unclaimed, &merged);
  ASSERT_EQ(with_merged.points.size(), 4u);
  EXPECT_EQ(with_merged.points[3].marker_index, protocol::kMerged);
  EXPECT_DOUBLE_EQ(with_merged.points[3].y, 8);
  EXPECT_FLOAT_EQ(with_merged.points[3].area_px, 15);
  // A marker re-acquired by the detector is sent, without its (guessed) label.
  auto markers = ThreeMarkers();
  markers[0].identity_sure = false;
  const auto unsure = MakeFrame2D(4, frame, markers, {1, 0, 2}, nullptr);
  ASSERT_EQ(unsure.points.size(), 2u);
  EXPECT_EQ(unsure.points[0].marker_index, protocol::kUnlabeled);
  EXPECT_DOUBLE_EQ(unsure.points[0].x, 10.5);
  EXPECT_EQ(unsure.points[1].marker_index, 2);
}

// In the naming frame a named marker merged with another is sent labelled where it was given
// (area 0); in any other frame, or unnamed, it is not sent.
TEST(MakeFrame2D, TheNamingFrameSendsMergedMarkersWhereTheyWereGiven) {
  Frame frame;
  frame.sequence = 0;
  const std::vector<int32_t> index = {1, 0, protocol::kUnlabeled};
  std::vector<TrackedMarker> markers = ThreeMarkers();  // RFHD merged
  markers[1].position_px = {50.5, 60.25};
  markers[2].state = TrackState::kMerged;  // EXTRA: not in the server's set
  const auto naming = MakeFrame2D(4, frame, markers, index, nullptr, nullptr, true);
  ASSERT_EQ(naming.points.size(), 2u);
  EXPECT_EQ(naming.points[0].marker_index, 1);  // LFHD, tracked
  EXPECT_EQ(naming.points[1].marker_index, 0);  // RFHD, merged, at its given position
  EXPECT_DOUBLE_EQ(naming.points[1].x, 50.5);
  EXPECT_DOUBLE_EQ(naming.points[1].y, 60.25);
  EXPECT_FLOAT_EQ(naming.points[1].area_px, 0.0f);
  EXPECT_EQ(MakeFrame2D(4, frame, markers, index, nullptr, nullptr, false).points.size(), 1u);
  markers[1].identity_sure = false;
  EXPECT_EQ(MakeFrame2D(4, frame, markers, index, nullptr, nullptr, true).points.size(), 1u);
}

TEST(StatusLine, CountsMarkersAndShowsTheLink) {
  ServerLinkStats link;
  link.state = LinkState::kConnecting;
  link.frames_sent = 1200;
  link.frames_dropped = 3;
  link.last_error = "connection refused";
  const std::string line = StatusLine("cam0", 119.96, ThreeMarkers(), link);
  EXPECT_NE(line.find("cam0: 120.0 fps"), std::string::npos) << line;
  EXPECT_NE(line.find("2 tracked, 1 merged, 0 lost"), std::string::npos) << line;
  EXPECT_NE(line.find("1200 sent, 3 dropped"), std::string::npos) << line;
  EXPECT_NE(line.find("connection refused"), std::string::npos) << line;
}

TEST(FrameStats, PrintsOncePerSecond) {
  const auto t0 = std::chrono::steady_clock::time_point{};
  FrameStats stats(t0);
  for (int i = 0; i < 60; ++i) stats.CountFrame();
  EXPECT_TRUE(stats.MaybeStatusLine("c", t0 + std::chrono::milliseconds(500), {}, {}).empty());
  const std::string line = stats.MaybeStatusLine("c", t0 + std::chrono::seconds(2), {}, {});
  EXPECT_NE(line.find("30.0 fps"), std::string::npos) << line;
}

TEST(ReadInitFromString, ParsesNamesAndPositions) {
  const auto markers = ReadInitFromString(
      "%YAML:1.0\nmarkers:\n  - {name: LFHD, x: 312.5, y: 101}\n  - {name: RFHD, x: 340, y: 99}\n",
      "init.yaml");
  ASSERT_TRUE(markers.ok()) << markers.error();
  ASSERT_EQ(markers->size(), 2u);
  EXPECT_EQ((*markers)[0].name, "LFHD");
  EXPECT_DOUBLE_EQ((*markers)[0].pixel.x(), 312.5);
  EXPECT_DOUBLE_EQ((*markers)[1].pixel.y(), 99);
}

TEST(ReadInitFromString, RejectsBadFilesNamingTheProblem) {
  const std::pair<const char*, const char*> cases[] = {
      {"%YAML:1.0\nmarkers: 3\n", "expected a list"},
      {"%YAML:1.0\nmarkers:\n  - {name: A, x: 1}\n", "markers[0]"},
      {"%YAML:1.0\nmarkers:\n  - {name: A, x: 1, y: 2}\n  - {name: A, x: 3, y: 4}\n", "duplicate"},
      {"%YAML:1.0\nmarkers:\n  - {name: \"\", x: 1, y: 2}\n", "name"},
      {"%YAML:1.0\nmarkers: [\n", "init.yaml"},
  };
  for (const auto& [yaml, expected] : cases) {
    const auto markers = ReadInitFromString(yaml, "init.yaml");
    ASSERT_FALSE(markers.ok()) << yaml;
    EXPECT_NE(markers.error().find(expected), std::string::npos) << markers.error();
    EXPECT_NE(markers.error().find("init.yaml"), std::string::npos) << markers.error();
  }
}

TEST(ReadInitFile, RoundTripsWhatWriteInitFileWrites) {
  const std::string path = ::testing::TempDir() + "/init_round_trip.yaml";
  ASSERT_TRUE(WriteInitFile(path, {{"LFHD", {1.25, 2.5}}, {"T10", {300, 400.125}}}).ok());
  const auto markers = ReadInitFile(path);
  ASSERT_TRUE(markers.ok()) << markers.error();
  ASSERT_EQ(markers->size(), 2u);
  EXPECT_EQ((*markers)[1].name, "T10");
  EXPECT_DOUBLE_EQ((*markers)[1].pixel.y(), 400.125);
  EXPECT_FALSE(ReadInitFile("/nonexistent/init.yaml").ok());
}

TrackedMarker Tracked(const std::string& name, Eigen::Vector2d at, bool sure = true) {
  TrackedMarker m;
  m.name = name;
  m.state = TrackState::kTracked;
  m.position_px = at;
  m.identity_sure = sure;
  return m;
}

// Sure labels on their own marker (within 1.5 px, or nearer it than any other), on another
// marker's, and unsure ones; markers the truth does not name, or not tracked, are not counted.
TEST(LabelAudit, CountsSureLabelsOnAnotherMarkersBlob) {
  LabelAudit audit({"A", "B", "C"});
  const std::vector<std::optional<Eigen::Vector2d>> truth = {
      Eigen::Vector2d(100, 100), Eigen::Vector2d(104, 100), std::nullopt};
  TrackedMarker lost = Tracked("B", {0, 0});
  lost.state = TrackState::kMissing;
  audit.Add({Tracked("A", {101.4, 100}), Tracked("B", {100.2, 100}), lost, Tracked("X", {104, 100}),
             Tracked("A", {50, 50}, /*sure=*/false)},
            truth);
  EXPECT_EQ(audit.counts().sure, 2u);
  EXPECT_EQ(audit.counts().sure_wrong, 1u);  // B on A's blob
  EXPECT_EQ(audit.counts().unsure, 1u);
  // Far from its own projection, but nearer it than any other: a bad centroid, not a wrong name.
  audit.Add({Tracked("A", {97, 100}), Tracked("B", {104, 100}), Tracked("C", {103, 100})}, truth);
  EXPECT_EQ(audit.counts().sure, 5u);
  EXPECT_EQ(audit.counts().sure_wrong, 2u);  // C, out of the image, on B's blob
  EXPECT_EQ(audit.Summary(),
            "5 sure labels, 2 on another marker's blob (40.00%), 1 tracked unsure");
}

}  // namespace
}  // namespace mocap
