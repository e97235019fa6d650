// common/formats/bvh_reader.h: our own writer's files (both skeletons, the CMU walk), another
// writer's layout, every malformed input it must name (line and what), and its limits.
#include "common/formats/bvh_reader.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>

#include "common/formats/bvh_writer.h"
#include "common/formats/c3d_reader.h"
#include "common/formats/motion_analysis.h"
#include "common/markers/marker_set.h"

namespace mocap {
namespace {

StatusOr<BvhMotion> Read(const std::string& text) {
  std::istringstream in(text);
  return ReadBvh(in, "t.bvh");
}

MarkerTake CmuWalk() {
  auto take = ReadC3dFile(MOCAP_SOURCE_DIR "/data/takes/07_01.c3d");
  EXPECT_TRUE(take.ok()) << take.error();
  return take.ok() ? *take : MarkerTake{};
}

// The numbers of line `line` (0-based) of `text`, as strtod reads them.
std::vector<double> NumbersOfLine(const std::string& text, int line) {
  std::istringstream in(text);
  std::string row;
  for (int i = 0; i <= line; ++i) std::getline(in, row);
  std::vector<double> numbers;
  std::istringstream cells(row);
  for (std::string cell; cells >> cell;) numbers.push_back(std::strtod(cell.c_str(), nullptr));
  return numbers;
}

int LineOf(const std::string& text, const std::string& start) {
  std::istringstream in(text);
  int n = 0;
  for (std::string line; std::getline(in, line); ++n) {
    if (line.rfind(start, 0) == 0) return n;
  }
  return -1;
}

TEST(BvhReader, ReadsOurMarkerSkeletonOnTheCmuWalk) {
  const MarkerTake take = CmuWalk();
  std::ostringstream out;
  WriteBvh(out, take);
  const auto bvh = Read(out.str());
  ASSERT_TRUE(bvh.ok()) << bvh.error();
  ASSERT_EQ(bvh->joints.size(), static_cast<size_t>(take.marker_count()) + 1);
  EXPECT_EQ(bvh->joints[0].name, ChooseBvhRoot(take, {}).name);
  EXPECT_EQ(bvh->joints[0].parent, -1);
  for (int m = 0; m < take.marker_count(); ++m) {
    const BvhJoint& joint = bvh->joints[m + 1];
    EXPECT_EQ(joint.name, take.marker_names[m]);
    EXPECT_EQ(joint.parent, 0);
    EXPECT_EQ(joint.first_channel, 3 * (m + 1));
    EXPECT_EQ(joint.channels,
              (std::vector<BvhChannel>{BvhChannel::kXposition, BvhChannel::kYposition,
                                       BvhChannel::kZposition}));
    ASSERT_TRUE(joint.end_site.has_value());
    EXPECT_EQ(joint.end_site->norm(), 0);
    EXPECT_EQ(bvh->IndexOf(take.marker_names[m]), m + 1);
  }
  EXPECT_EQ(bvh->joints[0].children.size(), static_cast<size_t>(take.marker_count()));
  EXPECT_EQ(bvh->channel_count, 3 * (take.marker_count() + 1));
  ASSERT_EQ(bvh->frame_count(), take.frame_count());
  EXPECT_NEAR(bvh->frame_time_s, 1.0 / take.frame_rate_hz, 1e-9);
  const int first_row = LineOf(out.str(), "Frame Time:") + 1;
  for (int f : {0, 100, take.frame_count() - 1}) {
    EXPECT_EQ(bvh->frames[f], NumbersOfLine(out.str(), first_row + f)) << "frame " << f;
  }
}

TEST(BvhReader, ReadsOurRotationalSkeletonOnTheCmuWalk) {
  const MarkerTake take = CmuWalk();
  auto set = ReadMarkerSetFile(MOCAP_SOURCE_DIR "/data/markersets/cmu41.yaml");
  ASSERT_TRUE(set.ok()) << set.error();
  BvhOptions options;
  options.skeleton = BvhSkeleton::kRotational;
  options.bones = BonesInTake(*set, take);
  std::ostringstream out;
  WriteBvh(out, take, options);
  const auto bvh = Read(out.str());
  ASSERT_TRUE(bvh.ok()) << bvh.error();
  const std::vector<BvhTreeJoint> tree = BuildBvhTree(take, options);
  ASSERT_EQ(bvh->joints.size(), tree.size() + 1);
  EXPECT_EQ(bvh->joints[0].channels.size(), 6u);
  int channels = 6;
  for (size_t j = 0; j < tree.size(); ++j) {
    const BvhJoint& joint = bvh->joints[j + 1];
    EXPECT_EQ(joint.name, take.marker_names[tree[j].marker]);
    EXPECT_EQ(joint.parent, tree[j].parent + 1);
    EXPECT_LT(joint.parent, static_cast<int>(j) + 1);
    EXPECT_EQ(joint.first_channel, channels);
    channels += static_cast<int>(joint.channels.size());
    EXPECT_EQ(joint.end_site.has_value(), joint.children.empty()) << joint.name;
  }
  EXPECT_EQ(bvh->channel_count, channels);
  ASSERT_EQ(bvh->frame_count(), take.frame_count());
  const int first_row = LineOf(out.str(), "Frame Time:") + 1;
  EXPECT_EQ(bvh->frames[7], NumbersOfLine(out.str(), first_row + 7));
}

TEST(BvhReader, ReadsAFileAndNamesAMissingOne) {
  const std::string path = ::testing::TempDir() + "/bvh_reader_walk.bvh";
  MarkerTake take = CmuWalk();
  take.positions.resize(5);
  ASSERT_TRUE(WriteBvhFile(path, take).ok());
  const auto bvh = ReadBvhFile(path);
  ASSERT_TRUE(bvh.ok()) << bvh.error();
  EXPECT_EQ(bvh->frame_count(), 5);
  const auto missing = ReadBvhFile(path + ".missing");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error(), path + ".missing: cannot open");
}

// A real file from another writer (CMU 131_01, cgspeed conversion: Zrotation Yrotation
// Xrotation, mixed CRLF/LF line endings, a trailing space after the ROOT's channels).
TEST(BvhReader, ReadsTheCmuBvhFile) {
  const auto bvh = ReadBvhFile(MOCAP_SOURCE_DIR "/data/takes/131_01.bvh");
  ASSERT_TRUE(bvh.ok()) << bvh.error();
  ASSERT_EQ(bvh->joints.size(), 31u);
  EXPECT_EQ(bvh->joints[0].name, "Hips");
  EXPECT_EQ(bvh->joints[0].channels[4], BvhChannel::kYrotation);
  EXPECT_EQ(bvh->channel_count, 96);
  EXPECT_EQ(bvh->frame_count(), 994);
  EXPECT_NEAR(1 / bvh->frame_time_s, 120, 1e-3);
  const int knee = bvh->IndexOf("LeftKnee");
  ASSERT_GT(knee, 0);
  EXPECT_EQ(bvh->joints[bvh->joints[knee].parent].name, "LeftHip");
  EXPECT_NEAR(bvh->joints[knee].offset.y(), -6.85026, 1e-9);
  int end_sites = 0;
  for (const BvhJoint& joint : bvh->joints) end_sites += joint.end_site.has_value();
  EXPECT_EQ(end_sites, 7);
}

// Braces on the keyword's line, CRLF, tabs, blank lines, names with spaces, a '+' sign, a joint
// without channels, channels in another order.
TEST(BvhReader, ReadsOtherWritersLayouts) {
  const std::string text =
      "HIERARCHY\r\nROOT Hips {\r\n\tOFFSET 0 0 0\r\n"
      "\tCHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\r\n"
      "\r\n  JOINT Left Up Leg\r\n  {\r\n    OFFSET +1.5 -2 3e1\r\n    CHANNELS 0\r\n"
      "    End Site {\r\n      OFFSET 0 -40 0\r\n    }\r\n  }\r\n"
      "  JOINT Spine\r\n  {\r\n    OFFSET 0 10 0\r\n    CHANNELS 1 Zrotation\r\n"
      "    End Site\r\n    {\r\n      OFFSET 0 5 0\r\n    }\r\n  }\r\n}\r\n"
      "MOTION\r\nFrames:\t2\r\nFrame Time: 0.0333333\r\n"
      "1 2 3 4 5 6 7\r\n\r\n-1 -2 -3 -4 -5 -6 -7.5\r\n\r\n";
  const auto bvh = Read(text);
  ASSERT_TRUE(bvh.ok()) << bvh.error();
  ASSERT_EQ(bvh->joints.size(), 3u);
  EXPECT_EQ(bvh->joints[0].name, "Hips");
  EXPECT_EQ(bvh->joints[1].name, "Left Up Leg");
  EXPECT_EQ(bvh->joints[1].offset, Eigen::Vector3d(1.5, -2, 30));
  EXPECT_TRUE(bvh->joints[1].channels.empty());
  EXPECT_EQ(*bvh->joints[1].end_site, Eigen::Vector3d(0, -40, 0));
  EXPECT_EQ(bvh->joints[2].parent, 0);
  EXPECT_EQ(bvh->joints[2].first_channel, 6);
  EXPECT_EQ(bvh->joints[0].channels[3], BvhChannel::kYrotation);
  EXPECT_EQ(bvh->joints[0].children, (std::vector<int>{1, 2}));
  EXPECT_EQ(bvh->channel_count, 7);
  EXPECT_NEAR(bvh->frame_time_s, 0.0333333, 1e-12);
  ASSERT_EQ(bvh->frame_count(), 2);
  EXPECT_EQ(bvh->frames[1], (std::vector<double>{-1, -2, -3, -4, -5, -6, -7.5}));
  EXPECT_STREQ(BvhChannelName(BvhChannel::kZrotation), "Zrotation");
  EXPECT_EQ(ParseBvhChannel("Xposition"), BvhChannel::kXposition);
  EXPECT_FALSE(ParseBvhChannel("xposition").has_value());
}

constexpr const char* kHead =
    "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition "
    "Zposition\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\nMOTION\n";

TEST(BvhReader, NamesTheLineAndWhatIsWrong) {
  const std::pair<std::string, std::string> cases[] = {
      {"", "t.bvh: empty, expected HIERARCHY"},
      {"\n\nHIERARCHIE\n", "t.bvh: line 3: expected HIERARCHY, found 'HIERARCHIE'"},
      {"HIERARCHY\n", "t.bvh: ends before ROOT"},
      {"HIERARCHY\nJOINT a\n", "line 2: JOINT before ROOT"},
      {"HIERARCHY\nROOT\n", "line 2: ROOT without a name"},
      {"HIERARCHY\nROOT a\nOFFSET 0 0 0\n", "line 3: expected '{', found 'OFFSET 0 0 0'"},
      {"HIERARCHY\nROOT a\n{\nCHANNELS 0\n", "line 4: 'a': CHANNELS before OFFSET"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0\n", "line 4: OFFSET needs 3 numbers, found 2"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 nan 0\n", "line 4: OFFSET: 'nan' is not a finite number"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nOFFSET 0 0 0\n", "line 5: 'a': a second OFFSET"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 7\n", "line 5: CHANNELS: the count must"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS -1\n", "line 5: CHANNELS: the count must"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 2 Xposition\n", "line 5: CHANNELS 2 names 1"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Wrotation\n",
       "line 5: CHANNELS: unknown channel 'Wrotation'"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 2 Xrotation Xrotation\n",
       "line 5: CHANNELS: 'Xrotation' twice"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nJOINT b\n",
       "line 5: 'a': OFFSET and CHANNELS must come before its children"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\n", "line 5: 'a' (line 2) has no CHANNELS"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Site\n{\n}\n",
       "line 8: the End Site of 'a' (line 6) has no OFFSET"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Site\n{\nJOINT b\n",
       "line 8: a JOINT inside the End Site of 'a'"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Site\n{\nEnd Site\n",
       "line 8: End Site outside a joint"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Site\n{\nCHANNELS 0\n",
       "line 8: CHANNELS outside a joint"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Site {\nOFFSET 0 0 0\n}\nEnd Site\n",
       "line 9: a second End Site in 'a'"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nEnd Sight\n",
       "line 6: expected 'End Site'"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nROOT b\n", "line 6: a second ROOT"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\nMOTION\n",
       "line 6: unexpected 'MOTION' in the hierarchy"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n", "t.bvh: ends inside the hierarchy"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n}\n",
       "line 7: expected MOTION, found '}'"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n",
       "t.bvh: no MOTION after the hierarchy"},
      {std::string(kHead), "t.bvh: ends before 'Frames:'"},
      {std::string(kHead) + "Frames: two\n", "line 12: expected 'Frames: N', found 'Frames: two'"},
      {std::string(kHead) + "Frames: -1\n", "line 12: Frames: -1 is not 0..10000000"},
      {std::string(kHead) + "Frames: 10000001\n", "line 12: Frames: 10000001 is not 0..10000000"},
      {std::string(kHead) + "Frames: 1\nFrame Time: 0\n",
       "line 13: expected 'Frame Time: SECONDS'"},
      {std::string(kHead) + "Frames: 1\nFrame Time: inf\n", "line 13: expected 'Frame Time:"},
      {std::string(kHead) + "Frames: 1\nFrame Time: 0.01\n1 2\n",
       "line 14: frame 0: 2 numbers, the hierarchy has 3 channels"},
      {std::string(kHead) + "Frames: 1\nFrame Time: 0.01\n1 2 1e999\n",
       "line 14: '1e999' is not a finite number"},
      {std::string(kHead) + "Frames: 1\nFrame Time: 0.01\n1 2 0x10\n",
       "line 14: '0x10' is not a finite number"},
      {std::string(kHead) + "Frames: 1\nFrame Time: 0.01\n1 2 3\n4 5 6\n",
       "line 15: a row after the 1 frames of 'Frames:'"},
      {std::string(kHead) + "Frames: 2\nFrame Time: 0.01\n1 2 3\n",
       "t.bvh: 'Frames: 2', but 1 rows"},
  };
  for (const auto& [text, expected] : cases) {
    const auto bvh = Read(text);
    ASSERT_FALSE(bvh.ok()) << "accepted:\n" << text;
    EXPECT_NE(bvh.error().find(expected), std::string::npos)
        << "expected '" << expected << "', got: " << bvh.error();
  }
}

TEST(BvhReader, LimitsAreCheckedBeforeAllocating) {
  // Joints: a ROOT with kMaxBvhJoints children is one too many.
  std::string joints = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  for (int j = 0; j < kMaxBvhJoints; ++j) joints += "JOINT j\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\n";
  auto bvh = Read(joints);
  ASSERT_FALSE(bvh.ok());
  EXPECT_NE(bvh.error().find("line 20481: more than 4096 joints"), std::string::npos)
      << bvh.error();
  // Frames x channels: 18 channels x 10 000 000 frames is over kMaxBvhValues.
  std::string wide =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition "
      "Zposition Xrotation Yrotation Zrotation\n";
  for (int j = 0; j < 2; ++j) {
    wide +=
        "JOINT j\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Xrotation "
        "Yrotation Zrotation\nEnd Site\n{\nOFFSET 0 0 0\n}\n}\n";
  }
  bvh = Read(wide + "}\nMOTION\nFrames: 10000000\n");
  ASSERT_FALSE(bvh.ok());
  EXPECT_NE(bvh.error().find("10000000 frames x 18 channels is more than 134217728 numbers"),
            std::string::npos)
      << bvh.error();
  // Line length: a row one byte over the limit.
  const std::string row(kMaxBvhLineBytes + 1, '1');
  bvh = Read(std::string(kHead) + "Frames: 1\nFrame Time: 0.01\n" + row + "\n");
  ASSERT_FALSE(bvh.ok());
  EXPECT_NE(bvh.error().find("t.bvh: line 14: longer than 1048576 bytes"), std::string::npos)
      << bvh.error();
  bvh = Read(std::string(kHead) + "Frames: 1\nFrame Time: 0.01\n" + row);  // no final newline
  ASSERT_FALSE(bvh.ok());
  EXPECT_NE(bvh.error().find("line 14: longer than"), std::string::npos) << bvh.error();
  // Exactly at the limit is a line (here, one number too few).
  bvh = Read(std::string(kHead) + "Frames: 1\nFrame Time: 0.01\n" + row.substr(1) + "\n");
  ASSERT_FALSE(bvh.ok());
  EXPECT_NE(bvh.error().find("line 14: frame 0: 1 numbers"), std::string::npos) << bvh.error();
}

}  // namespace
}  // namespace mocap
