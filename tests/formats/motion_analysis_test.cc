// Motion analyzer (issue 7): bone lengths, joint angles, statistics and their CSV files.
#include "common/formats/motion_analysis.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <sstream>

#include "common/formats/c3d_reader.h"

namespace mocap {
namespace {

// A at x = 100, B at the origin, C at y = 50: a right angle at B.
MarkerTake RightAngle() {
  MarkerTake take;
  take.marker_names = {"A", "B", "C"};
  take.frame_rate_hz = 100;
  take.positions = {{{100, 0, 0}, {0, 0, 0}, {0, 50, 0}},
                    {{100, 0, 5}, {0, 0, 5}, {0, 50, 5}},
                    {{100, 0, 0}, {0, 0, 0}, MarkerTake::Missing()}};
  return take;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(MotionAnalysis, ARightAngleIsNinetyDegrees) {
  const MarkerTake take = RightAngle();
  const MotionAnalysis analysis = AnalyzeMotion(take, {{0, 1}, {1, 2}});
  ASSERT_EQ(analysis.angles.size(), 1u);
  EXPECT_EQ(analysis.angles[0].centre, 1);
  EXPECT_EQ(AngleName(analysis, 0), "A-B-C");
  EXPECT_NEAR(analysis.angle_deg[0][0], 90.0, 1e-9);
  EXPECT_NEAR(analysis.angle_deg[0][1], 90.0, 1e-9);
  EXPECT_TRUE(std::isnan(analysis.angle_deg[0][2]));  // C missing
  EXPECT_NEAR(analysis.length[0][0], 100.0, 1e-9);
  EXPECT_NEAR(analysis.length[1][1], 50.0, 1e-9);
  EXPECT_TRUE(std::isnan(analysis.length[1][2]));
  EXPECT_NEAR(analysis.length[0][2], 100.0, 1e-9);  // A-B still seen
}

TEST(MotionAnalysis, EveryPairOfBonesMeetingAtAMarker) {
  // A star at 0 with three bones, plus a bone away from it: 3 angles at 0, 1 at 3.
  const std::vector<JointAngle> angles = FindJointAngles({{0, 1}, {0, 2}, {3, 0}, {3, 4}});
  ASSERT_EQ(angles.size(), 4u);
  EXPECT_EQ(std::count_if(angles.begin(), angles.end(), [](auto& a) { return a.centre == 0; }), 3);
  EXPECT_EQ(std::count_if(angles.begin(), angles.end(), [](auto& a) { return a.centre == 3; }), 1);
}

TEST(MotionAnalysis, CsvHasEmptyCellsWhereAMarkerIsMissing) {
  const MarkerTake take = RightAngle();
  const MotionAnalysis analysis = AnalyzeMotion(take, {{0, 1}, {1, 2}});
  std::ostringstream out;
  WriteMotionCsv(out, analysis);
  const std::vector<std::string> lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "frame,time_s,A-B_mm,B-C_mm,A-B-C_deg");
  EXPECT_EQ(lines[1], "1,0.000000,100.000000,50.000000,90.000000");
  EXPECT_EQ(lines[3], "3,0.020000,100.000000,,");
  std::ostringstream stats;
  WriteMotionStatsCsv(stats, analysis);
  const std::vector<std::string> rows = Lines(stats.str());
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], "quantity,unit,mean,std,min,max,samples");
  EXPECT_EQ(rows[1], "A-B,mm,100.000000,0.000000,100.000000,100.000000,3");
  EXPECT_EQ(rows[3], "A-B-C,deg,90.000000,0.000000,90.000000,90.000000,2");
}

TEST(MotionAnalysis, StatisticsOverTheTake) {
  const SeriesStats s = Summarize({1, 2, NAN, 3, 6});
  EXPECT_EQ(s.samples, 4);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(14.0 / 3));  // sample std, n - 1
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 6);
  EXPECT_EQ(Summarize({NAN}).samples, 0);
}

TEST(MotionAnalysis, StatsFileNameGetsStatsBeforeTheExtension) {
  EXPECT_EQ(MotionStatsPath("take/take_motion.csv"), "take/take_motion_stats.csv");
  EXPECT_EQ(MotionStatsPath("out"), "out_stats");
}

// Bone-length variation on the CMU walk's ground truth (a quality measure): a rigid pair on the
// head barely changes; the figures are printed for the note.
TEST(MotionAnalysis, RigidHeadBoneIsSteadyOnTheCmuWalk) {
  auto take = ReadC3dFile(MOCAP_SOURCE_DIR "/data/takes/07_01.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  auto set = ReadMarkerSetFile(MOCAP_SOURCE_DIR "/data/markersets/cmu41.yaml");
  ASSERT_TRUE(set.ok()) << set.error();
  const MotionAnalysis analysis = AnalyzeMotion(*take, BonesInTake(*set, *take));
  ASSERT_EQ(analysis.bones.size(), set->bones.size());
  std::vector<double> stds;
  int worst = 0;
  for (size_t b = 0; b < analysis.bones.size(); ++b) {
    const SeriesStats s = Summarize(analysis.length[b]);
    ASSERT_GT(s.samples, 0) << BoneName(analysis, static_cast<int>(b));
    stds.push_back(s.std);
    if (s.std > stds[worst]) worst = static_cast<int>(b);
    if (BoneName(analysis, static_cast<int>(b)) == "LFHD-RFHD") {
      EXPECT_LT(s.std, 5.0);
      std::cout << "CMU walk LFHD-RFHD: mean " << s.mean << " mm, std " << s.std << " mm\n";
      EXPECT_NEAR(s.mean, 150, 100);  // a head's width, mm
    }
  }
  const double worst_std = stds[worst];
  const std::string worst_name = BoneName(analysis, worst);
  std::nth_element(stds.begin(), stds.begin() + stds.size() / 2, stds.end());
  std::cout << "CMU walk bone-length std: median " << stds[stds.size() / 2] << " mm over "
            << stds.size() << " bones, max " << worst_std << " mm (" << worst_name << ")\n";
  EXPECT_EQ(analysis.angles.size(), FindJointAngles(analysis.bones).size());
  EXPECT_GT(analysis.angles.size(), analysis.bones.size());
}

}  // namespace
}  // namespace mocap
