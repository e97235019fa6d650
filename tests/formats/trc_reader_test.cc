#include "common/formats/trc_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace mocap {
namespace {

const std::string kTakes = MOCAP_SOURCE_DIR "/data/takes/";

// Reference values read from the file with an independent Python script.
TEST(ReadTrcFile, OpenSimWalk) {
  const auto take = ReadTrcFile(kTakes + "markers_walk.trc");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->marker_count(), 41);
  EXPECT_EQ(take->frame_count(), 238);
  EXPECT_DOUBLE_EQ(take->frame_rate_hz, 100);
  EXPECT_EQ(take->units, LengthUnit::kMillimetre);
  EXPECT_EQ(take->up_axis, UpAxis::kY);
  EXPECT_EQ(take->first_frame, 1);
  EXPECT_EQ(take->marker_names[0], "R.Shoulder");
  EXPECT_EQ(take->marker_names[20], "R.Knee");
  EXPECT_EQ(take->marker_names[40], "L.Toe");
  const auto expect = [&](int f, int m, double x, double y, double z) {
    EXPECT_NEAR(take->positions[f][m].x(), x, 1e-9) << f << " " << m;
    EXPECT_NEAR(take->positions[f][m].y(), y, 1e-9) << f << " " << m;
    EXPECT_NEAR(take->positions[f][m].z(), z, 1e-9) << f << " " << m;
  };
  expect(0, 0, -652.630, 1529.542, -94.520);
  expect(0, 40, -412.723, 57.077, -251.120);
  expect(120, 20, 1042.591, 555.298, -97.643);
  expect(237, 0, 2305.031, 1522.685, -100.799);
}

std::string SmallTrc(const std::string& num_frames, const std::string& rows,
                     const std::string& units = "mm", const std::string& eol = "\n") {
  return "PathFileType\t4\t(X/Y/Z)\tsmall.trc" + eol +
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
         "\tOrigNumFrames" +
         eol + "60\t60\t" + num_frames + "\t2\t" + units + "\t60\t5\t" + num_frames + eol +
         "Frame#\tTime\ts1:A\t\t\tB\t\t" + eol + "\t\tX1\tY1\tZ1\tX2\tY2\tZ2" + eol + eol + rows;
}

TEST(ReadTrc, TrustsRowsAndReadsEmptyCellsAsMissing) {
  std::istringstream in(SmallTrc("10",  // the header claims 10 frames; there are 3 rows
                                 "5\t0.0\t1\t2\t3\t4\t5\t6\n"
                                 "6\t0.016\t\t\t\t7\t8\t9\n"
                                 "7\t0.033\t1.5\t2.5\t3.5\n"));
  const auto take = ReadTrc(in, "small.trc");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->marker_names, (std::vector<std::string>{"A", "B"}));
  ASSERT_EQ(take->frame_count(), 3);
  EXPECT_EQ(take->first_frame, 5);
  EXPECT_DOUBLE_EQ(take->frame_rate_hz, 60);
  EXPECT_EQ(take->positions[0][1], Eigen::Vector3d(4, 5, 6));
  EXPECT_FALSE(take->IsVisible(1, 0));
  EXPECT_TRUE(std::isnan(take->positions[1][0].z()));
  EXPECT_EQ(take->positions[1][1], Eigen::Vector3d(7, 8, 9));
  EXPECT_EQ(take->positions[2][0], Eigen::Vector3d(1.5, 2.5, 3.5));
  EXPECT_FALSE(take->IsVisible(2, 1));  // short row: trailing marker missing
}

TEST(ReadTrc, MetresAndCrlf) {
  std::istringstream in(SmallTrc("1", "1\t0\t0.1\t0.2\t0.3\t0.4\t0.5\t0.6\r\n", "m", "\r\n"));
  const auto take = ReadTrc(in, "crlf.trc");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->units, LengthUnit::kMetre);
  ASSERT_EQ(take->frame_count(), 1);
  EXPECT_EQ(take->positions[0][1], Eigen::Vector3d(0.4, 0.5, 0.6));
}

TEST(ReadTrcBadInput, Errors) {
  const auto error_of = [](const std::string& text) {
    std::istringstream in(text);
    const auto take = ReadTrc(in, "bad.trc");
    EXPECT_FALSE(take.ok());
    return take.ok() ? std::string() : take.error();
  };
  EXPECT_NE(error_of("hello\n").find("bad.trc: TRC header ends at line 2"), std::string::npos);
  EXPECT_NE(error_of("a\nb\nc\nd\ne\n").find("bad.trc: line 1: not a TRC file"), std::string::npos);
  EXPECT_NE(error_of(SmallTrc("1", "1\t0\t1\t2\tx\t4\t5\t6\n")).find("line 7: column 5: 'x'"),
            std::string::npos);
  EXPECT_NE(error_of(SmallTrc("1", "1\t0\t1\t2\t3\t4\t5\t6\t7\n")).find("line 7: 9 cells"),
            std::string::npos);
  EXPECT_NE(error_of(SmallTrc("1", "one\t0\n")).find("Frame# 'one'"), std::string::npos);
  EXPECT_NE(error_of(SmallTrc("1", "", "furlongs")).find("Units 'furlongs'"), std::string::npos);
  std::string wrong_count = SmallTrc("1", "");
  wrong_count.replace(wrong_count.find("\t2\tmm"), 5, "\t3\tmm");
  EXPECT_NE(error_of(wrong_count).find("NumMarkers says 3"), std::string::npos);
  std::string too_long = SmallTrc("1", "1\t0\t" + std::string(kMaxTrcLineBytes + 10, '1'));
  EXPECT_NE(error_of(too_long).find("longer than"), std::string::npos);
}

TEST(ReadTrcFile, MissingFileNamesIt) {
  const auto take = ReadTrcFile("/nonexistent/walk.trc");
  ASSERT_FALSE(take.ok());
  EXPECT_NE(take.error().find("/nonexistent/walk.trc"), std::string::npos);
}

}  // namespace
}  // namespace mocap
