#include "common/formats/c3d_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "common/markers/marker_set.h"
#include "tests/formats/c3d_builder.h"

namespace mocap {
namespace {

const std::string kTakes = MOCAP_SOURCE_DIR "/data/takes/";

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void ExpectPoint(const MarkerTake& take, int frame, int marker, double x, double y, double z,
                 double tolerance = 1e-3) {
  ASSERT_LT(frame, take.frame_count());
  ASSERT_LT(marker, take.marker_count());
  const Eigen::Vector3d& p = take.positions[frame][marker];
  EXPECT_NEAR(p.x(), x, tolerance) << "frame " << frame << " marker " << marker;
  EXPECT_NEAR(p.y(), y, tolerance) << "frame " << frame << " marker " << marker;
  EXPECT_NEAR(p.z(), z, tolerance) << "frame " << frame << " marker " << marker;
}

int CountMissing(const MarkerTake& take) {
  int missing = 0;
  for (int f = 0; f < take.frame_count(); ++f) {
    for (int m = 0; m < take.marker_count(); ++m) missing += take.IsVisible(f, m) ? 0 : 1;
  }
  return missing;
}

// Reference values below were read from the files with an independent Python (struct) script.
TEST(ReadC3dFile, CmuWalkFloatStorage) {
  const auto take = ReadC3dFile(kTakes + "07_01.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->marker_count(), 41);
  EXPECT_EQ(take->frame_count(), 316);
  EXPECT_EQ(take->first_frame, 235);
  EXPECT_DOUBLE_EQ(take->frame_rate_hz, 120);
  EXPECT_EQ(take->units, LengthUnit::kMillimetre);
  EXPECT_EQ(take->up_axis, UpAxis::kZ);
  EXPECT_EQ(take->marker_names[0], "LFIN");  // "liu:LFIN" without its subject prefix
  EXPECT_EQ(take->marker_names[5], "LELB");
  EXPECT_EQ(take->marker_names[40], "RMT5");
  EXPECT_EQ(CountMissing(*take), 0);
  ExpectPoint(*take, 0, 0, -1297.3255615234375, 670.2674560546875, 1035.845947265625);
  ExpectPoint(*take, 0, 40, -1374.11083984375, 421.99017333984375, 16.910585403442383);
  ExpectPoint(*take, 100, 5, -611.9397583007812, 798.1092529296875, 1145.469482421875);
  ExpectPoint(*take, 315, 1, 1906.3734130859375, 663.3700561523438, 957.103515625);
}

TEST(ReadC3dFile, Walking2GapsAreNaN) {
  const auto take = ReadC3dFile(kTakes + "walking2.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->marker_count(), 44);
  EXPECT_EQ(take->frame_count(), 1249);
  EXPECT_DOUBLE_EQ(take->frame_rate_hz, 250);
  EXPECT_EQ(take->marker_names[0], "RTH1");
  EXPECT_EQ(take->marker_names[43], "RKJC");
  EXPECT_EQ(CountMissing(*take), 27567);  // every point with a negative residual
  // RTH1 is first seen in frame 206; before that all three coordinates are NaN.
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_TRUE(std::isnan(take->positions[0][0][axis]));
    EXPECT_TRUE(std::isnan(take->positions[205][0][axis]));
  }
  ExpectPoint(*take, 206, 0, -2565.473388671875, 305.5486755371094, 855.6091918945312);
  ExpectPoint(*take, 600, 2, 22.765777587890625, 361.4045104980469, 677.4093017578125);
  ExpectPoint(*take, 500, 1, -567.420654296875, 418.06085205078125, 1703.62744140625);
  // The computed joint centres (markers 30..43) are missing in 835 frames each.
  for (int m = 30; m < 44; ++m) {
    int missing = 0;
    for (int f = 0; f < take->frame_count(); ++f) missing += take->IsVisible(f, m) ? 0 : 1;
    EXPECT_EQ(missing, 835) << take->marker_names[m];
  }
}

TEST(ReadC3dFile, Eb015IntegerStorageUsesOnlyUsedLabels) {
  const auto take = ReadC3dFile(kTakes + "Eb015pi.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->marker_count(), 26);  // 48 labels, POINT:USED = 26
  EXPECT_EQ(take->frame_count(), 450);
  EXPECT_DOUBLE_EQ(take->frame_rate_hz, 50);
  EXPECT_EQ(take->units, LengthUnit::kMillimetre);  // "mm  " padded
  EXPECT_EQ(take->marker_names[0], "RFT1");
  EXPECT_EQ(take->marker_names[24], "PV3");
  EXPECT_EQ(take->marker_names[25], "pv4");
  EXPECT_EQ(CountMissing(*take), 226);
  ExpectPoint(*take, 0, 0, 248.58334074169397, 226.83334009349346, 37.41666778177023);
  ExpectPoint(*take, 0, 25, -18.000000536441803, 183.16667212545872, 947.4166949018836);
  ExpectPoint(*take, 449, 1, 291.0000086724758, 2238.7500667199492, 87.08333592861891);
}

TEST(ReadC3dFile, Eb015FloatAgreesWithIntegerWithinQuantization) {
  const auto integer = ReadC3dFile(kTakes + "Eb015pi.c3d");
  const auto real = ReadC3dFile(kTakes + "Eb015pr.c3d");
  ASSERT_TRUE(integer.ok()) << integer.error();
  ASSERT_TRUE(real.ok()) << real.error();
  ASSERT_EQ(real->marker_count(), 26);
  ASSERT_EQ(real->frame_count(), 450);
  EXPECT_EQ(real->marker_names, integer->marker_names);
  const double half_step = 0.5 * 0.0833333358168602 + 1e-3;
  double max_difference = 0;
  for (int f = 0; f < 450; ++f) {
    for (int m = 0; m < 26; ++m) {
      ASSERT_EQ(real->IsVisible(f, m), integer->IsVisible(f, m)) << f << " " << m;
      if (!real->IsVisible(f, m)) continue;
      max_difference = std::max(
          max_difference, (real->positions[f][m] - integer->positions[f][m]).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(max_difference, half_step);
  ExpectPoint(*real, 100, 5, -64.75, 431.0833435058594, 34.75);
}

testing::C3dSpec TwoMarkerSpec(int processor, bool float_storage) {
  testing::C3dSpec spec;
  spec.processor = processor;
  spec.float_storage = float_storage;
  spec.scale = 0.05;
  spec.rate_hz = 60;
  spec.first_frame = 7;
  spec.labels = {"bob:HEAD", "bob:TOE ", "EXTRA"};
  spec.used = 2;
  spec.analog_per_frame = 3;
  spec.points = {{{{1.25, -2.5, 1000.75, 1}}, {{0, 0, 0, 1}}},
                 {{{-301.5, 12.0, 7.5, -1}}, {{40.05, 50.1, -60.15, 2}}},
                 {{{3.0, 4.0, 5.0, 0}}, {{-1.0, -2.0, -3.0, 3}}}};
  return spec;
}

void ExpectTwoMarkerTake(const MarkerTake& take, double tolerance) {
  EXPECT_EQ(take.marker_names, (std::vector<std::string>{"HEAD", "TOE"}));
  EXPECT_EQ(take.frame_count(), 3);
  EXPECT_EQ(take.first_frame, 7);
  EXPECT_DOUBLE_EQ(take.frame_rate_hz, 60);
  ExpectPoint(take, 0, 0, 1.25, -2.5, 1000.75, tolerance);
  EXPECT_FALSE(take.IsVisible(0, 1));  // exactly (0,0,0)
  EXPECT_FALSE(take.IsVisible(1, 0));  // negative residual
  ExpectPoint(take, 1, 1, 40.05, 50.1, -60.15, tolerance);
  ExpectPoint(take, 2, 0, 3.0, 4.0, 5.0, tolerance);
  ExpectPoint(take, 2, 1, -1.0, -2.0, -3.0, tolerance);
}

TEST(ParseC3d, AllProcessorsAndStorages) {
  for (const int processor : {84, 85, 86}) {
    for (const bool float_storage : {false, true}) {
      SCOPED_TRACE("processor " + std::to_string(processor) + (float_storage ? " float" : " int"));
      const std::string bytes = testing::BuildC3d(TwoMarkerSpec(processor, float_storage));
      const auto take = ParseC3d(bytes, "built.c3d");
      ASSERT_TRUE(take.ok()) << take.error();
      ExpectTwoMarkerTake(*take, float_storage ? 1e-4 : 0.025 + 1e-6);
    }
  }
}

TEST(ParseC3d, DecFloatKnownBytes) {
  // VAX F-float 1.0 is the words 0x4080 0x0000, stored little-endian: 80 40 00 00.
  testing::C3dSpec spec = TwoMarkerSpec(85, true);
  std::string bytes = testing::BuildC3d(spec);
  const std::size_t first_x = 2 * 512;
  bytes.replace(first_x, 4, std::string("\x80\x40\x00\x00", 4));
  const auto take = ParseC3d(bytes, "dec.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_DOUBLE_EQ(take->positions[0][0].x(), 1.0);
}

TEST(ParseC3d, UnitsMetresAndCentimetres) {
  testing::C3dSpec spec = TwoMarkerSpec(84, true);
  spec.units = "m";
  auto take = ParseC3d(testing::BuildC3d(spec), "m.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->units, LengthUnit::kMetre);
  ExpectPoint(*take, 0, 0, 1.25, -2.5, 1000.75, 1e-4);
  spec.units = "cm";
  take = ParseC3d(testing::BuildC3d(spec), "cm.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->units, LengthUnit::kMillimetre);
  ExpectPoint(*take, 0, 0, 12.5, -25, 10007.5, 1e-3);
  spec.units = "in";
  take = ParseC3d(testing::BuildC3d(spec), "in.c3d");
  ASSERT_FALSE(take.ok());
  EXPECT_NE(take.error().find("in.c3d: POINT:UNITS 'in'"), std::string::npos) << take.error();
}

TEST(ParseC3d, MissingLabelsGetNames) {
  testing::C3dSpec spec = TwoMarkerSpec(84, false);
  spec.labels = {"ONLY"};
  const auto take = ParseC3d(testing::BuildC3d(spec), "few.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  EXPECT_EQ(take->marker_names, (std::vector<std::string>{"ONLY", "M2"}));
}

TEST(ParseC3dBadInput, TruncatedFilesGiveErrors) {
  const std::string bytes = FileBytes(kTakes + "07_01.c3d");
  ASSERT_EQ(bytes.size(), 214976u);
  for (const std::size_t size : {0ul, 10ul, 511ul, 600ul, 2000ul, 8000ul, 100000ul, 214975ul}) {
    const auto take = ParseC3d(bytes.substr(0, size), "cut.c3d");
    ASSERT_FALSE(take.ok()) << size;
    EXPECT_EQ(take.error().rfind("cut.c3d: ", 0), 0u) << take.error();
  }
  const auto take = ParseC3d(bytes.substr(0, 100000), "cut.c3d");
  EXPECT_NE(take.error().find("truncated"), std::string::npos) << take.error();
}

TEST(ParseC3dBadInput, BadHeaders) {
  std::string bytes = testing::BuildC3d(TwoMarkerSpec(84, false));
  std::string bad = bytes;
  bad[1] = 0x12;
  EXPECT_NE(ParseC3d(bad, "x.c3d").error().find("not a C3D file"), std::string::npos);
  bad = bytes;
  bad[512 + 3] = 99;
  EXPECT_NE(ParseC3d(bad, "x.c3d").error().find("unknown processor type 99"), std::string::npos);
  bad = bytes;
  bad[0] = 100;  // parameter block past the end
  EXPECT_NE(ParseC3d(bad, "x.c3d").error().find("parameter section"), std::string::npos);
  bad = bytes;
  bad[8] = 1, bad[9] = 0;  // last frame 1 before first frame 7
  EXPECT_NE(ParseC3d(bad, "x.c3d").error().find("last frame"), std::string::npos);
  // The first parameter's type byte (after the group record and "USED" + offset) made invalid.
  bad = bytes;
  bad[512 + 4 + 2 + 5 + 3 + 2 + 4 + 2] = 3;
  EXPECT_NE(ParseC3d(bad, "x.c3d").error().find("unknown data type 3"), std::string::npos)
      << ParseC3d(bad, "x.c3d").error();
}

TEST(ParseC3dBadInput, TooManyMarkers) {
  testing::C3dSpec spec = TwoMarkerSpec(84, false);
  spec.used = kMaxMarkers + 1;
  const auto take = ParseC3d(testing::BuildC3d(spec), "big.c3d");
  ASSERT_FALSE(take.ok());
  EXPECT_NE(take.error().find("limit"), std::string::npos) << take.error();
}

TEST(ParseC3dBadInput, CorruptedBytesNeverCrash) {
  const std::string original = FileBytes(kTakes + "Eb015pi.c3d");
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> where(0, 10 * 512);
  std::uniform_int_distribution<int> value(0, 255);
  int failures = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string bytes = original;
    for (int k = 0; k < 8; ++k) bytes[where(rng)] = static_cast<char>(value(rng));
    const auto take = ParseC3d(bytes, "fuzz.c3d");
    if (!take.ok()) {
      ++failures;
      EXPECT_EQ(take.error().rfind("fuzz.c3d: ", 0), 0u) << take.error();
    }
  }
  EXPECT_GT(failures, 0);  // some of the corrupted headers and parameters must be rejected
}

TEST(ReadC3dFile, MissingFileNamesIt) {
  const auto take = ReadC3dFile("/nonexistent/walk.c3d");
  ASSERT_FALSE(take.ok());
  EXPECT_NE(take.error().find("/nonexistent/walk.c3d"), std::string::npos);
}

}  // namespace
}  // namespace mocap
