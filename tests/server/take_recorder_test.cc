// The recorder end to end without a network: cameras, marker set and groups of projected known
// points go in; the take folder, its journal and its exports come out, re-triangulated.
#include "server/take_recorder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "common/camera/camera_io.h"
#include "common/formats/c3d_reader.h"
#include "common/formats/csv_reader.h"
#include "common/formats/trc_reader.h"
#include "server/export/take_passes.h"
#include "server/take/journal_file.h"
#include "server/take/take_folder.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

const std::vector<Eigen::Vector3d> kPoints = {{0, 0, 1}, {0.3, -0.2, 1.4}, {-0.4, 0.1, 0.6}};

Camera RingCamera(int i) {
  const double a = 2 * M_PI * i / 3;
  return testing::LookAtCamera({5 * std::cos(a), 5 * std::sin(a), 2}, {0, 0, 1});
}

// The points moved by 1 mm per frame along x.
Eigen::Vector3d PointAt(int m, uint64_t sequence) {
  return kPoints[m] + Eigen::Vector3d(0.001 * static_cast<double>(sequence), 0, 0);
}

Group MakeGroup(uint64_t sequence, const std::vector<Camera>& cameras, int skip_marker = -1) {
  Group g;
  g.key = static_cast<int64_t>(sequence);
  g.sequence = sequence;
  for (int slot = 0; slot < static_cast<int>(cameras.size()); ++slot) {
    View v;
    v.camera_slot = slot;
    v.capture_server_t_ns = static_cast<int64_t>(sequence) * 10'000'000;
    v.frame.camera_id = static_cast<uint32_t>(slot);
    v.frame.sequence = sequence;
    for (int m = 0; m < static_cast<int>(kPoints.size()); ++m) {
      if (m == skip_marker) continue;
      const auto px = cameras[slot].ProjectToPixel(PointAt(m, sequence));
      v.frame.points.push_back({m, px->x(), px->y(), 10.f});
    }
    g.views.push_back(std::move(v));
  }
  return g;
}

struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("mocap_take_" + std::to_string(getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { fs::remove_all(path); }
  ~TempDir() { fs::remove_all(path); }
};

TakeRecorderOptions Options(const TempDir& dir) {
  TakeRecorderOptions o;
  o.out_dir = dir.path.string();
  o.sync_mode = SyncMode::kSequence;
  o.configured_period_ns = 10'000'000;  // 100 Hz
  o.log = [](const std::string&) {};
  return o;
}

void Feed(TakeRecorder& recorder, const std::vector<Camera>& cameras, int groups) {
  for (int slot = 0; slot < 3; ++slot)
    recorder.OnCamera(slot, "cam" + std::to_string(slot), cameras[slot]);
  MarkerSet set;
  set.names = {"A", "B", "C"};
  set.reference = 1;
  recorder.OnMarkerSet(set);
  for (int g = 0; g < groups; ++g) {
    EXPECT_TRUE(recorder.OnGroup(MakeGroup(100 + g, cameras, g == 3 ? 2 : -1), 10'000'000));
  }
}

TEST(TakeRecorder, RecordsJournalsAndExportsEveryFormat) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  TakeRecorder recorder(Options(dir));
  recorder.Start();
  Feed(recorder, cameras, 0);  // known before the take starts: journalled at its start
  recorder.StartTake();
  EXPECT_TRUE(recorder.recording());
  for (int g = 0; g < 10; ++g) {
    recorder.OnGroup(MakeGroup(100 + g, cameras, g == 3 ? 2 : -1), 10'000'000);
  }
  recorder.StopTake();
  recorder.WaitIdle();
  const auto takes = recorder.finished_takes();
  ASSERT_EQ(takes.size(), 1u);
  const std::string take_dir = takes[0].dir;
  EXPECT_EQ(takes[0].groups, 10u);
  EXPECT_TRUE(fs::exists(fs::path(take_dir) / "journal.mcj"));
  EXPECT_EQ(take::ReadTakeState(take_dir), "finished");
  EXPECT_NE(fs::path(take_dir).filename().string().find("_001"), std::string::npos);

  auto trc = ReadTrcFile(take_dir + "/take.trc");
  ASSERT_TRUE(trc.ok()) << trc.error();
  ASSERT_EQ(trc->frame_count(), 10);
  EXPECT_EQ(trc->first_frame, 101);
  EXPECT_DOUBLE_EQ(trc->frame_rate_hz, 100);
  EXPECT_EQ(trc->marker_names, (std::vector<std::string>{"A", "B", "C"}));
  for (int f = 0; f < 10; ++f) {
    for (int m = 0; m < 3; ++m) {
      if (f == 3 && m == 2) {
        EXPECT_FALSE(trc->IsVisible(f, m));
        continue;
      }
      EXPECT_LT((trc->positions[f][m] - PointAt(m, 100 + f) * 1000).norm(), 1e-3) << f << " " << m;
    }
  }
  auto c3d = ReadC3dFile(take_dir + "/take.c3d");
  ASSERT_TRUE(c3d.ok()) << c3d.error();
  EXPECT_EQ(c3d->frame_count(), 10);
  EXPECT_FALSE(c3d->IsVisible(3, 2));
  auto csv = ReadCsvFile(take_dir + "/take.csv");
  ASSERT_TRUE(csv.ok()) << csv.error();
  EXPECT_EQ(csv->frame_count(), 10);
  EXPECT_FALSE(csv->IsVisible(3, 2));
  EXPECT_TRUE(fs::exists(take_dir + "/take.bvh"));

  // A second take gets the next number.
  recorder.StartTake();
  recorder.OnGroup(MakeGroup(500, cameras), 10'000'000);
  recorder.StopTake();
  recorder.WaitIdle();
  ASSERT_EQ(recorder.finished_takes().size(), 2u);
  EXPECT_NE(recorder.finished_takes()[1].dir.find("_002"), std::string::npos);
}

// Group 105 was released with camera 0 alone (too few views to triangulate live); cameras 1
// and 2 came late. Their LateView records put the group's markers into the exports.
TEST(TakeRecorder, LateViewsAreRecordedAndExported) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  TakeRecorder recorder(Options(dir));
  recorder.Start();
  Feed(recorder, cameras, 0);
  recorder.StartTake();
  Group late_group = MakeGroup(105, cameras);
  for (int g = 0; g < 10; ++g) {
    Group group = MakeGroup(100 + g, cameras);
    if (g == 5) group.views.resize(1);
    EXPECT_TRUE(recorder.OnGroup(group, 10'000'000));
    if (g == 7) {
      for (int slot = 1; slot < 3; ++slot) {
        EXPECT_TRUE(recorder.OnLateView({late_group.views[slot], 105}));
      }
    }
  }
  recorder.StopTake();
  recorder.WaitIdle();
  ASSERT_EQ(recorder.finished_takes().size(), 1u);
  const std::string take_dir = recorder.finished_takes()[0].dir;
  auto trc = ReadTrcFile(take_dir + "/take.trc");
  ASSERT_TRUE(trc.ok()) << trc.error();
  ASSERT_EQ(trc->frame_count(), 10);
  for (int m = 0; m < 3; ++m) {
    ASSERT_TRUE(trc->IsVisible(5, m)) << m;
    EXPECT_LT((trc->positions[5][m] - PointAt(m, 105) * 1000).norm(), 1e-3) << m;
  }
  std::ifstream state(take_dir + "/take.json");
  const std::string json((std::istreambuf_iterator<char>(state)), {});
  EXPECT_NE(json.find("\"late_views\": 2"), std::string::npos) << json;
}

TEST(TakeRecorder, GroupsOutsideATakeAreNotKept) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  TakeRecorder recorder(Options(dir));
  recorder.Start();
  Feed(recorder, cameras, 5);
  recorder.WaitIdle();
  EXPECT_TRUE(recorder.finished_takes().empty());
  EXPECT_TRUE(take::ListTakes(dir.path.string()).empty());
}

TEST(TakeRecorder, UnfinishedTakeIsRecoveredAtTheNextStart) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  std::string take_dir;
  {
    TakeRecorder recorder(Options(dir));
    recorder.Start();
    recorder.StartTake();
    Feed(recorder, cameras, 8);
    recorder.Shutdown();
    take_dir = recorder.finished_takes().at(0).dir;
  }
  // Make it look like a crash: no take.json, the journal cut inside its last records.
  fs::remove(fs::path(take_dir) / "take.json");
  const fs::path journal = fs::path(take_dir) / "journal.mcj";
  fs::resize_file(journal, fs::file_size(journal) - 700);
  TakeRecorder again(Options(dir));
  again.Start();
  again.WaitIdle();
  const auto takes = again.finished_takes();
  ASSERT_EQ(takes.size(), 1u);
  EXPECT_TRUE(takes[0].recovered);
  EXPECT_EQ(take::ReadTakeState(take_dir), "recovered");
  EXPECT_GE(takes[0].groups, 5u);
  EXPECT_LT(takes[0].groups, 8u);
  auto trc = ReadTrcFile(take_dir + "/take.trc");
  ASSERT_TRUE(trc.ok()) << trc.error();
  EXPECT_EQ(trc->frame_count(), static_cast<int>(takes[0].groups));
  std::ifstream state(fs::path(take_dir) / "take.json");
  const std::string text((std::istreambuf_iterator<char>(state)), {});
  EXPECT_NE(text.find("\"dropped\""), std::string::npos) << text;
}

TEST(TakeExport, CalibFolderReplacesTheJournalledCameras) {
  TempDir dir;
  const std::vector<Camera> truth = {RingCamera(0), RingCamera(1), RingCamera(2)};
  // A bad calibration: the whole rig 5 cm off (consistent, so no view is an outlier and the
  // robust triangulation cannot hide it; the markers come out 5 cm off).
  std::vector<Camera> wrong = truth;
  for (Camera& c : wrong)
    c.translation_cam_from_world -= c.rotation_cam_from_world * Eigen::Vector3d(0.05, 0, 0);
  std::string take_dir;
  {
    TakeRecorder recorder(Options(dir));
    recorder.Start();
    for (int slot = 0; slot < 3; ++slot)
      recorder.OnCamera(slot, "cam" + std::to_string(slot), wrong[slot]);
    recorder.StartTake();
    for (int g = 0; g < 4; ++g) recorder.OnGroup(MakeGroup(g, truth), 10'000'000);
    recorder.Shutdown();
    take_dir = recorder.finished_takes().at(0).dir;
  }
  const fs::path rig = dir.path / "rig";
  fs::create_directories(rig);
  for (int slot = 0; slot < 3; ++slot) {
    const std::string name = "cam" + std::to_string(slot) + ".yaml";
    ASSERT_TRUE(WriteCameraFile((rig / name).string(), truth[slot]).ok());
  }
  auto bad = LoadTake(take_dir, {});
  ExportOptions options;
  options.calib_dir = rig.string();
  auto good = LoadTake(take_dir, options);
  ASSERT_TRUE(bad.ok() && good.ok());
  EXPECT_EQ(good->recalibrated, (std::vector<std::string>{"cam0", "cam1", "cam2"}));
  const double bad_error = (bad->take.positions[0][0] - PointAt(0, 0) * 1000).norm();
  const double good_error = (good->take.positions[0][0] - PointAt(0, 0) * 1000).norm();
  EXPECT_NEAR(bad_error, 50.0, 1.0);  // mm
  EXPECT_LT(good_error, 1e-3);
}

// Records one take of `groups` groups (make_group(g)) with the ring cameras and `set`; returns
// its folder.
std::string RecordTake(const TempDir& dir, const std::vector<Camera>& cameras, const MarkerSet& set,
                       int groups, const std::function<Group(int)>& make_group) {
  TakeRecorder recorder(Options(dir));
  recorder.Start();
  for (int slot = 0; slot < 3; ++slot)
    recorder.OnCamera(slot, "cam" + std::to_string(slot), cameras[slot]);
  recorder.OnMarkerSet(set);
  recorder.StartTake();
  for (int g = 0; g < groups; ++g) recorder.OnGroup(make_group(g), 10'000'000);
  recorder.Shutdown();
  return recorder.finished_takes().at(0).dir;
}

TEST(TakeExport, MarkersReplaceTheJournalledSetWhenTheNamesMatch) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  const std::string take_dir = RecordTake(dir, cameras, MarkerSet{{"A", "B", "C"}, {}, 1, {}}, 4,
                                          [&](int g) { return MakeGroup(g, cameras); });
  ExportOptions options;
  options.marker_set = MarkerSet{{"A", "B", "C"}, {{0, 2}}, 1, {}};
  options.marker_set->pose_m = {Eigen::Vector3d(0, 0, 1), std::nullopt, Eigen::Vector3d(0, 0, 0)};
  auto relabelled = LoadTake(take_dir, options);
  ASSERT_TRUE(relabelled.ok()) << relabelled.error();
  EXPECT_EQ(relabelled->marker_set, *options.marker_set);
  EXPECT_EQ(relabelled->take.frame_count(), 4);

  options.marker_set->names = {"A", "C", "B"};  // the clients' labels index the take's order
  auto refused = LoadTake(take_dir, options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find("--markers"), std::string::npos) << refused.error();
  EXPECT_NE(refused.error().find("same order"), std::string::npos) << refused.error();
}

Eigen::Vector3d CloseToA(uint64_t sequence) {
  return PointAt(0, sequence) + Eigen::Vector3d(0.1, 0.15, 0.1);
}

TEST(TakeExport, AMarkerNamedLateFromItsBonesIsFilledInFromTheGroupsBefore) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  const auto c_unnamed = [&](int g) {  // C, 20 cm from A, named by no camera
    Group group = MakeGroup(g, cameras);
    for (int slot = 0; slot < 3; ++slot) {
      auto& c = group.views[slot].frame.points[2];
      const auto px = cameras[slot].ProjectToPixel(CloseToA(g));
      c = {protocol::kUnlabeled, px->x(), px->y(), c.area_px};
    }
    return group;
  };
  const std::string take_dir = RecordTake(
      dir, cameras, MarkerSet{{"A", "B", "C"}, {{0, 2}}, std::nullopt, {}}, 12, c_unnamed);
  ExportOptions forward_only;
  forward_only.backward_pass = false;
  auto loaded = LoadTake(take_dir, forward_only);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  ASSERT_EQ(loaded->take.frame_count(), 12);
  // Group 0 has no live partner to name it by; from group 1 on C is there, the groups before
  // its name was decided included.
  EXPECT_FALSE(loaded->take.IsVisible(0, 2));
  for (int f = 1; f < 12; ++f) {
    EXPECT_TRUE(loaded->take.IsVisible(f, 2)) << f;
    if (!loaded->take.IsVisible(f, 2)) continue;
    EXPECT_LT((loaded->take.positions[f][2] - CloseToA(f) * 1000).norm(), 1e-3) << f;
  }
  // Backwards, C is followed from group 1 into group 0.
  auto both = LoadTake(take_dir, {});
  ASSERT_TRUE(both.ok()) << both.error();
  EXPECT_EQ(both->backward_samples, 1);
  ASSERT_TRUE(both->take.IsVisible(0, 2));
  EXPECT_LT((both->take.positions[0][2] - CloseToA(0) * 1000).norm(), 1e-3);
}

TEST(TakeExport, TwoPassesAgreeWithOneOnAPlainTake) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  const std::string take_dir =
      RecordTake(dir, cameras, MarkerSet{{"A", "B", "C"}, {}, 1, {}}, 20,
                 [&](int g) { return MakeGroup(g, cameras, g == 3 ? 2 : -1); });
  ExportOptions options;
  auto two = LoadTake(take_dir, options);
  options.two_pass = false;
  auto one = LoadTake(take_dir, options);
  ASSERT_TRUE(two.ok() && one.ok());
  ASSERT_EQ(two->take.frame_count(), 20);
  for (int f = 0; f < 20; ++f)
    for (int m = 0; m < 3; ++m) {
      ASSERT_EQ(two->take.IsVisible(f, m), one->take.IsVisible(f, m)) << f << " " << m;
      if (two->take.IsVisible(f, m)) {
        EXPECT_LT((two->take.positions[f][m] - one->take.positions[f][m]).norm(), 1e-9);
      }
    }
}

// A recorded take's journal, mapped and labelled once forwards (the export's first rows).
struct ScannedTake {
  explicit ScannedTake(const std::string& take_dir)
      : file(take::MappedFile::Open(take::JournalPath(take_dir))) {
    if (file.ok()) take::ScanJournal((*file)->data(), (*file)->size(), &visitor);
  }
  StatusOr<std::unique_ptr<take::MappedFile>> file;
  LoadedTake loaded;
  Retriangulator visitor{{}, &loaded, nullptr};
};

// The gap bridge reads a gap's group again from the journal, with the cameras of that group:
// B taken out of the labelled rows in groups 5 and 6 is measured again from its 2D points.
TEST(TakeExport, TheGapBridgeMeasuresAGapFromTheJournalledPoints) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  const std::string take_dir = RecordTake(dir, cameras, MarkerSet{{"A", "B", "C"}, {}, 1, {}}, 12,
                                          [&](int g) { return MakeGroup(g, cameras); });
  ScannedTake scanned(take_dir);
  ASSERT_TRUE(scanned.file.ok()) << scanned.file.error();
  const auto& file = scanned.file;
  Retriangulator& visitor = scanned.visitor;
  ASSERT_EQ(visitor.frames_.size(), 12u);
  for (size_t g = 5; g < 7; ++g) visitor.frames_[g].positions_m[1] = MarkerTake::Missing();
  auto bridged = BridgeGaps((*file)->data(), (*file)->size(), &visitor, {}, 3);
  ASSERT_TRUE(bridged.ok()) << bridged.error();
  EXPECT_EQ(*bridged, 2);
  for (size_t g = 5; g < 7; ++g) {
    EXPECT_LT((visitor.frames_[g].positions_m[1] - PointAt(1, g)).norm(), 1e-6) << g;
  }
  // A journal cut short: the group cannot be read again, an error naming it; the rows stand.
  visitor.frames_[5].positions_m[1] = MarkerTake::Missing();
  auto cut =
      BridgeGaps((*file)->data(), visitor.group_records_[5].records.begin + 4, &visitor, {}, 3);
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.error().find("gap bridge: group 5"), std::string::npos) << cut.error();
  EXPECT_FALSE(std::isfinite(visitor.frames_[5].positions_m[1].x()));
}

// A naming camera's given position (a labelled point of area 0: where the marker was named)
// measures nothing: B, missing from the rows in group 5, is sent by cam1 as a blob, by cam0 as a
// given position only, and cam2 does not see it. One view of B: no bridge.
TEST(TakeExport, TheGapBridgeDoesNotMeasureFromAGivenPosition) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  const std::string take_dir =
      RecordTake(dir, cameras, MarkerSet{{"A", "B", "C"}, {}, 1, {}}, 12, [&](int g) {
        Group group = MakeGroup(g, cameras);
        if (g != 5) return group;
        for (View& v : group.views) {
          auto& points = v.frame.points;
          if (v.camera_slot == 0) points[1].area_px = 0;  // given, not seen
          if (v.camera_slot == 2) points.erase(points.begin() + 1);
        }
        return group;
      });
  ScannedTake scanned(take_dir);
  ASSERT_TRUE(scanned.file.ok()) << scanned.file.error();
  const auto& file = scanned.file;
  Retriangulator& visitor = scanned.visitor;
  ASSERT_EQ(visitor.frames_.size(), 12u);
  visitor.frames_[5].positions_m[1] = MarkerTake::Missing();
  auto bridged = BridgeGaps((*file)->data(), (*file)->size(), &visitor, {}, 3);
  ASSERT_TRUE(bridged.ok()) << bridged.error();
  EXPECT_EQ(*bridged, 0);
  EXPECT_FALSE(std::isfinite(visitor.frames_[5].positions_m[1].x()));
}

// C is named by cam0 alone (the others send it unlabelled) and hidden from cam2 for the first
// 10 groups: forwards it needs 3 cameras to be named, so it starts at group 10; the backward
// pass follows it from there to group 0 in the 2 cameras that see it.
TEST(TakeExport, TheBackwardPassFollowsAMarkerBackIntoTheGroupsBeforeItWasFound) {
  TempDir dir;
  const std::vector<Camera> cameras = {RingCamera(0), RingCamera(1), RingCamera(2)};
  const auto c_late = [&](int g) {
    Group group = MakeGroup(g, cameras);
    for (int slot = 1; slot < 3; ++slot)
      group.views[slot].frame.points[2].marker_index = protocol::kUnlabeled;
    if (g < 10) group.views[2].frame.points.pop_back();
    return group;
  };
  const std::string take_dir =
      RecordTake(dir, cameras, MarkerSet{{"A", "B", "C"}, {}, 1, {}}, 20, c_late);
  ExportOptions options;
  options.backward_pass = false;
  auto forward = LoadTake(take_dir, options);
  auto both = LoadTake(take_dir, {});
  ASSERT_TRUE(forward.ok() && both.ok());
  ASSERT_EQ(both->take.frame_count(), 20);
  EXPECT_EQ(forward->backward_samples, 0);
  EXPECT_EQ(both->backward_samples, 10);
  for (int f = 0; f < 20; ++f) {
    EXPECT_EQ(forward->take.IsVisible(f, 2), f >= 10) << f;
    ASSERT_TRUE(both->take.IsVisible(f, 2)) << f;
    EXPECT_LT((both->take.positions[f][2] - PointAt(2, f) * 1000).norm(), 1e-3) << f;
    for (int m = 0; m < 2; ++m) {
      ASSERT_TRUE(both->take.IsVisible(f, m));
      EXPECT_LT((both->take.positions[f][m] - forward->take.positions[f][m]).norm(), 1e-9);
    }
  }
}

TEST(TakeExport, NotATakeFolderIsAClearError) {
  TempDir dir;
  fs::create_directories(dir.path);
  auto loaded = LoadTake(dir.path.string(), {});
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().find("not a take folder: no journal.mcj"), std::string::npos)
      << loaded.error();
  std::ofstream(dir.path / "journal.mcj") << "hello";
  loaded = LoadTake(dir.path.string(), {});
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.error().find("journal header"), std::string::npos) << loaded.error();
}

}  // namespace
}  // namespace mocap
