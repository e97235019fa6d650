#include <gtest/gtest.h>

#include <sstream>

#include "common/formats/csv_writer.h"
#include "common/formats/trc_writer.h"

namespace mocap {
namespace {

MarkerTake SmallTake() {
  MarkerTake take;
  take.marker_names = {"LFHD", "RFHD"};
  take.frame_rate_hz = 120;
  take.units = LengthUnit::kMillimetre;
  take.first_frame = 5;
  take.positions = {{{1, 2, 3}, {4, 5, 6}}, {MarkerTake::Missing(), {7.5, -8.25, 9}}};
  return take;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

TEST(TrcWriter, OpenSimLayout) {
  std::ostringstream out;
  WriteTrc(out, SmallTake(), "take.trc");
  const auto lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 8u);
  EXPECT_EQ(lines[0], "PathFileType\t4\t(X/Y/Z)\ttake.trc");
  EXPECT_EQ(lines[2], "120.000000\t120.000000\t2\t2\tmm\t120.000000\t5\t2");
  EXPECT_EQ(lines[3], "Frame#\tTime\tLFHD\t\t\tRFHD\t\t");
  EXPECT_EQ(lines[4], "\t\tX1\tY1\tZ1\tX2\tY2\tZ2");
  EXPECT_EQ(lines[5], "");
  EXPECT_EQ(lines[6],
            "5\t0.000000\t1.000000\t2.000000\t3.000000\t4.000000\t5.000000\t6.000000");
  // A missing marker is empty cells, never zero.
  EXPECT_EQ(lines[7], "6\t0.008333\t\t\t\t7.500000\t-8.250000\t9.000000");
}

TEST(CsvWriter, HeaderAndEmptyCellsForMissing) {
  std::ostringstream out;
  WriteCsv(out, SmallTake());
  const auto lines = Lines(out.str());
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "frame,time_s,LFHD_x_mm,LFHD_y_mm,LFHD_z_mm,RFHD_x_mm,RFHD_y_mm,RFHD_z_mm");
  EXPECT_EQ(lines[2], "6,0.008333,,,,7.500000,-8.250000,9.000000");
}

TEST(WritersBadInput, UnwritablePathNamesIt) {
  const Status status = WriteCsvFile("/nonexistent-dir/take.csv", SmallTake());
  ASSERT_FALSE(status);
  EXPECT_NE(status.error().find("/nonexistent-dir/take.csv"), std::string::npos);
}

}  // namespace
}  // namespace mocap
