#include "common/markers/marker_set.h"

#include <gtest/gtest.h>

#include "common/formats/take_reader.h"

namespace mocap {
namespace {

TEST(MarkerSet, ReadsNamesBonesReference) {
  const auto set = ReadMarkerSetFromString(
      "markers: [LFHD, RFHD, C7]\nbones: [[LFHD, RFHD], [RFHD, C7]]\nreference: C7\n", "set.yaml");
  ASSERT_TRUE(set) << set.error();
  EXPECT_EQ(set->size(), 3);
  ASSERT_EQ(set->bones.size(), 2u);
  EXPECT_EQ(set->bones[1], (Bone{1, 2}));
  EXPECT_EQ(set->reference, 2);
}

TEST(MarkerSet, ReadsMapEntries) {
  const auto set = ReadMarkerSetFromString(
      "%YAML:1.0\nmarkers: [{name: nose, x: 320, y: 240}, {name: chin, x: 322, y: 330}]\n",
      "face.yaml");
  ASSERT_TRUE(set) << set.error();
  EXPECT_EQ(set->names, (std::vector<std::string>{"nose", "chin"}));
}

TEST(MarkerSet, RoundTrip) {
  MarkerSet set;
  set.names = {"A", "B", "C"};
  set.bones = {{0, 1}, {1, 2}};
  set.reference = 0;
  set.pose_m = {Eigen::Vector3d(0.125, -1.5, 1.0625), std::nullopt, Eigen::Vector3d(2, 0, -0.25)};
  const std::string path = ::testing::TempDir() + "/markers_roundtrip.yaml";
  ASSERT_TRUE(WriteMarkerSetFile(path, set));
  const auto back = ReadMarkerSetFile(path);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(*back, set);
}

TEST(MarkerSetBadInput, Errors) {
  EXPECT_FALSE(ReadMarkerSetFromString("markers: [A, A]\n", "dup.yaml"));
  const auto unknown = ReadMarkerSetFromString("markers: [A, B]\nbones: [[A, Z]]\n", "b.yaml");
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().find("b.yaml"), std::string::npos);
  EXPECT_NE(unknown.error().find("Z"), std::string::npos);
  EXPECT_FALSE(ReadMarkerSetFromString("bones: []\n", "none.yaml"));
  EXPECT_FALSE(ReadMarkerSetFromString("markers: [A]\nreference: Q\n", "r.yaml"));
  EXPECT_FALSE(ReadMarkerSetFromString("::: [[[", "junk.yaml"));
}

TEST(MarkerSet, ReadsAPoseOfSomeMarkers) {
  const auto set = ReadMarkerSetFromString(
      "markers: [A, B, C]\npose_m: [[C, 1, 2.5, -3], [A, 0.5, 0, 0]]\n", "posed.yaml");
  ASSERT_TRUE(set) << set.error();
  ASSERT_EQ(set->pose_m.size(), 3u);
  EXPECT_EQ(set->pose_m[2], Eigen::Vector3d(1, 2.5, -3));
  EXPECT_FALSE(set->pose_m[1]);
  EXPECT_DOUBLE_EQ(*set->PoseDistanceM(0, 2), (Eigen::Vector3d(0.5, -2.5, 3)).norm());
  EXPECT_FALSE(set->PoseDistanceM(0, 1));
  EXPECT_FALSE(set->PoseDistanceM(0, 7));
}

TEST(MarkerSetBadInput, PoseErrorsNameTheEntry) {
  const auto error = [](const std::string& pose) {
    const auto set = ReadMarkerSetFromString("markers: [A, B]\npose_m: " + pose + "\n", "p.yaml");
    return set ? std::string("(read)") : set.error();
  };
  EXPECT_NE(error("[[Q, 1, 2, 3]]").find("'Q' is not one of the markers"), std::string::npos);
  EXPECT_NE(error("[[A, 1, 2, 3], [A, 1, 2, 3]]").find("'A' is given twice"), std::string::npos);
  EXPECT_NE(error("[[A, 1, x, 3]]").find("'A': x, y, z must be numbers"), std::string::npos);
  EXPECT_NE(error("[[A, 1, 2]]").find("[name, x, y, z]"), std::string::npos);
  EXPECT_NE(error("{A: 1}").find("key 'pose_m'"), std::string::npos);
  EXPECT_NE(error("[[A, 1, 2, 3], [B, 1, 2, 3], [A, 1, 2, 3]]").find("3 entries for 2"),
            std::string::npos);
  EXPECT_NE(error("[[A, 1, 2, .inf]]").find("finite"), std::string::npos);
}

TEST(MarkerSet, StripSubjectPrefix) {
  EXPECT_EQ(StripSubjectPrefix("liu:LFHD"), "LFHD");
  EXPECT_EQ(StripSubjectPrefix("RKNE "), "RKNE");
  EXPECT_EQ(StripSubjectPrefix("plain"), "plain");
}

TEST(MarkerSet, MirrorMarkersPairsTheLeftAndRightNames) {
  const auto set = ReadMarkerSetFile(MOCAP_SOURCE_DIR "/data/markersets/cmu41.yaml");
  ASSERT_TRUE(set) << set.error();
  const std::vector<int> mirror = MirrorMarkers(*set);
  ASSERT_EQ(mirror.size(), 41u);
  EXPECT_EQ(mirror[set->IndexOf("LTOE")], set->IndexOf("RTOE"));
  EXPECT_EQ(mirror[set->IndexOf("RMT5")], set->IndexOf("LMT5"));
  EXPECT_EQ(mirror[set->IndexOf("LFHD")], set->IndexOf("RFHD"));
  EXPECT_EQ(mirror[set->IndexOf("C7")], -1);
  EXPECT_EQ(mirror[set->IndexOf("STRN")], -1);
  EXPECT_EQ(mirror[set->IndexOf("RBAC")], -1);  // no LBAC in the CMU set
  int paired = 0;
  for (int m = 0; m < set->size(); ++m) {
    if (mirror[m] < 0) continue;
    ++paired;
    EXPECT_EQ(mirror[mirror[m]], m);
  }
  EXPECT_EQ(paired, 36);  // 41 less C7, T10, CLAV, STRN, RBAC
}

TEST(MarkerSet, MirrorMarkersKnowsTheUsualSpellings) {
  MarkerSet set;
  set.names = {"l_knee",    "r_knee", "Ankle_L", "Ankle_R", "LeftHand",
               "RightHand", "Lx",     "Rx",      "LOW"};
  const std::vector<int> mirror = MirrorMarkers(set);
  EXPECT_EQ(mirror, (std::vector<int>{1, 0, 3, 2, 5, 4, -1, -1, -1}));
}

}  // namespace
}  // namespace mocap

namespace mocap {
namespace {

// The set the demo uses for the OpenSim walk: the take's own names in its order, every marker
// on a bone, left and right paired.
TEST(MarkerSet, TheRajagopalSetNamesTheOpenSimWalksMarkers) {
  const auto set = ReadMarkerSetFile(MOCAP_SOURCE_DIR "/data/markersets/rajagopal41.yaml");
  ASSERT_TRUE(set) << set.error();
  const auto take = ReadTakeFile(MOCAP_SOURCE_DIR "/data/takes/markers_walk.trc");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(set->names, take->marker_names);
  std::vector<bool> on_bone(set->names.size(), false);
  for (const Bone& b : set->bones) on_bone[b.from] = on_bone[b.to] = true;
  for (size_t m = 0; m < on_bone.size(); ++m) EXPECT_TRUE(on_bone[m]) << set->names[m];
  const std::vector<int> mirror = MirrorMarkers(*set);
  EXPECT_EQ(mirror[set->IndexOf("R.Heel")], set->IndexOf("L.Heel"));
  EXPECT_EQ(mirror[set->IndexOf("S2")], -1);
}

}  // namespace
}  // namespace mocap
