#include "common/formats/c3d_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "common/formats/c3d_reader.h"

namespace mocap {
namespace {

const std::string kTakes = MOCAP_SOURCE_DIR "/data/takes/";

MarkerTake SmallTake() {
  MarkerTake take;
  take.marker_names = {"LFHD", "RFHD", "C7"};
  take.frame_rate_hz = 120;
  take.units = LengthUnit::kMillimetre;
  take.first_frame = 7;
  take.positions = {{{1, 2, 3}, {4, 5, 6}, MarkerTake::Missing()},
                    {MarkerTake::Missing(), {7.5, -8.25, 9}, {-1000.125, 2000.5, 3.75}}};
  return take;
}

// Points equal up to float storage (one float ulp); the same markers missing.
void ExpectSamePoints(const MarkerTake& a, const MarkerTake& b) {
  ASSERT_EQ(a.frame_count(), b.frame_count());
  ASSERT_EQ(a.marker_count(), b.marker_count());
  for (int f = 0; f < a.frame_count(); ++f) {
    for (int m = 0; m < a.marker_count(); ++m) {
      ASSERT_EQ(a.IsVisible(f, m), b.IsVisible(f, m)) << "frame " << f << " marker " << m;
      if (!a.IsVisible(f, m)) continue;
      for (int k = 0; k < 3; ++k) {
        const double v = a.positions[f][m][k];
        ASSERT_NEAR(b.positions[f][m][k], v, std::abs(v) * 1.2e-7 + 1e-9)
            << "frame " << f << " marker " << m;
      }
    }
  }
}

uint16_t U16(const std::string& bytes, size_t at) {
  return static_cast<uint16_t>(static_cast<uint8_t>(bytes[at]) |
                               static_cast<uint8_t>(bytes[at + 1]) << 8);
}
float F32(const std::string& bytes, size_t at) {
  float v;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

TEST(C3dWriter, HeaderAndParameterSection) {
  const std::string bytes = C3dBytes(SmallTake());
  ASSERT_GE(bytes.size(), 1024u);
  EXPECT_EQ(static_cast<uint8_t>(bytes[0]), 2);     // parameters at block 2
  EXPECT_EQ(static_cast<uint8_t>(bytes[1]), 0x50);
  EXPECT_EQ(U16(bytes, 2), 3);                      // points
  EXPECT_EQ(U16(bytes, 6), 7);                      // first frame
  EXPECT_EQ(U16(bytes, 8), 8);                      // last frame
  EXPECT_LT(F32(bytes, 12), 0);                     // negative scale: float storage
  EXPECT_FLOAT_EQ(F32(bytes, 20), 120);
  EXPECT_EQ(static_cast<uint8_t>(bytes[512 + 3]), 84);  // Intel
  const int data_start = U16(bytes, 16);
  EXPECT_EQ(bytes.size(), (data_start - 1) * 512u + 2 * 3 * 16);
  for (const char* name : {"POINT", "USED", "LABELS", "RATE", "UNITS", "SCALE", "FRAMES",
                           "DATA_START"}) {
    EXPECT_NE(bytes.find(name, 512), std::string::npos) << name;
  }
  // Missing point: residual -1.
  const size_t frame0 = (data_start - 1) * 512u;
  EXPECT_FLOAT_EQ(F32(bytes, frame0 + 2 * 16 + 12), -1.0f);
  EXPECT_GT(F32(bytes, frame0 + 12), 0.0f);
}

TEST(C3dWriter, OurReaderReadsItBack) {
  const MarkerTake take = SmallTake();
  auto read = ParseC3d(C3dBytes(take), "small.c3d");
  ASSERT_TRUE(read.ok()) << read.error();
  EXPECT_EQ(read->marker_names, take.marker_names);
  EXPECT_DOUBLE_EQ(read->frame_rate_hz, 120);
  EXPECT_EQ(read->first_frame, 7);
  EXPECT_EQ(read->units, LengthUnit::kMillimetre);
  ExpectSamePoints(take, *read);
}

TEST(C3dWriter, MetresAndManyMarkers) {
  MarkerTake take;
  take.units = LengthUnit::kMetre;
  take.frame_rate_hz = 250;
  for (int m = 0; m < 300; ++m) take.marker_names.push_back("M" + std::to_string(m));
  take.positions.assign(3, std::vector<Eigen::Vector3d>(300));
  for (int f = 0; f < 3; ++f) {
    for (int m = 0; m < 300; ++m) take.positions[f][m] = Eigen::Vector3d(f, m * 0.01, 1 + m);
  }
  take.positions[1][299] = MarkerTake::Missing();
  auto read = ParseC3d(C3dBytes(take), "many.c3d");
  ASSERT_TRUE(read.ok()) << read.error();
  EXPECT_EQ(read->marker_names, take.marker_names);  // LABELS then LABELS2
  EXPECT_EQ(read->units, LengthUnit::kMetre);
  ExpectSamePoints(take, *read);
}

TEST(C3dWriter, InterpolatedSamplesHaveResidualZero) {
  C3dWriteOptions options;
  options.interpolated = {{false, true, false}, {false, false, false}};
  const std::string bytes = C3dBytes(SmallTake(), options);
  const size_t frame0 = (U16(bytes, 16) - 1) * 512u;
  EXPECT_FLOAT_EQ(F32(bytes, frame0 + 16 + 12), 0.0f);
  EXPECT_FLOAT_EQ(F32(bytes, frame0 + 12), 1.0f);
}

class BundledTakes : public ::testing::TestWithParam<const char*> {};

TEST_P(BundledTakes, RoundTripThroughOurReaderAndWriter) {
  auto original = ReadC3dFile(kTakes + GetParam());
  ASSERT_TRUE(original.ok()) << original.error();
  auto again = ParseC3d(C3dBytes(*original), GetParam());
  ASSERT_TRUE(again.ok()) << again.error();
  EXPECT_EQ(again->marker_names, original->marker_names);
  EXPECT_DOUBLE_EQ(again->frame_rate_hz, original->frame_rate_hz);
  EXPECT_EQ(again->first_frame, original->first_frame);
  EXPECT_EQ(again->units, original->units);
  ExpectSamePoints(*original, *again);
}

INSTANTIATE_TEST_SUITE_P(C3dWriter, BundledTakes,
                         ::testing::Values("07_01.c3d", "walking2.c3d", "Eb015pi.c3d",
                                           "Eb015pr.c3d"));

}  // namespace
}  // namespace mocap
