#include "common/camera/matlab_extrinsic.h"

#include <gtest/gtest.h>

#include <sstream>

namespace mocap {
namespace {

// The Extrinsic.txt printed in the original system's report (figure 5.9), and the projection
// matrix it printed (figure 5.10).
const char* kReportFile =
    "0: -366.205\n1: -158.44\n2: 1064.9\n3: 0.0176124\n4: 0.999206\n5: 0.0357522\n"
    "6: 0.998781\n7: -0.0159334\n8: -0.0467153\n9: -0.0461086\n10: 0.0365314\n"
    "11: -0.998268\n12: 893.976\n13: 308.967\n14: 903.172\n15: 218.51\n";

TEST(MatlabExtrinsic, ReportVectorGivesReportProjection) {
  std::istringstream in(kReportFile);
  const auto cam = ParseMatlabExtrinsic(in, "Extrinsic.txt", 320, 240);
  ASSERT_TRUE(cam) << cam.error();
  Matrix34d expected;
  expected << 26.7913, 878.452, -349.652, 1639.33, 910.267, -24.5983, -185.137, 89591.5,
      0.0357522, -0.0467153, -0.998268, 1064.9;
  const Matrix34d p = cam->ProjectionMatrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double scale = std::max(std::abs(expected(r, c)), 1.0);
      EXPECT_LE(std::abs(p(r, c) - expected(r, c)) / scale, 1e-3)
          << "entry (" << r << "," << c << "): " << p(r, c) << " vs " << expected(r, c);
    }
  }
  EXPECT_EQ(cam->units, LengthUnit::kMillimetre);
  EXPECT_EQ(cam->image_width, 320);
}

TEST(MatlabExtrinsic, PrefixesAreOptional) {
  std::string plain;
  std::istringstream in(kReportFile);
  std::string line;
  while (std::getline(in, line)) plain += line.substr(line.find(':') + 2) + "\r\n";
  std::istringstream plain_in(plain);
  const auto cam = ParseMatlabExtrinsic(plain_in, "plain.txt", 320, 240);
  ASSERT_TRUE(cam) << cam.error();
  EXPECT_NEAR(cam->intrinsics.fx, 893.976, 1e-9);
  EXPECT_NEAR(cam->intrinsics.cy, 218.51, 1e-9);
}

TEST(MatlabExtrinsicBadInput, TooFewNumbers) {
  std::istringstream in("0: 1\n1: 2\n");
  const auto cam = ParseMatlabExtrinsic(in, "short.txt", 320, 240);
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("short.txt"), std::string::npos);
  EXPECT_NE(cam.error().find("found 2"), std::string::npos) << cam.error();
}

TEST(MatlabExtrinsicBadInput, TooManyNumbers) {
  std::istringstream in(std::string(kReportFile) + "16: 7\n");
  EXPECT_FALSE(ParseMatlabExtrinsic(in, "long.txt", 320, 240));
}

TEST(MatlabExtrinsicBadInput, NotANumberNamesLine) {
  std::string text = kReportFile;
  text.replace(text.find("893.976"), 7, "eight93");
  std::istringstream in(text);
  const auto cam = ParseMatlabExtrinsic(in, "bad.txt", 320, 240);
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("bad.txt:13"), std::string::npos) << cam.error();
}

TEST(MatlabExtrinsicBadInput, NotARotation) {
  std::string text = kReportFile;
  text.replace(text.find("0.998781"), 8, "5.000000");
  std::istringstream in(text);
  const auto cam = ParseMatlabExtrinsic(in, "rot.txt", 320, 240);
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("rotation"), std::string::npos) << cam.error();
}

TEST(MatlabExtrinsicBadInput, PrefixOutOfOrder) {
  std::string text = kReportFile;
  text.replace(text.find("5: "), 3, "9: ");
  std::istringstream in(text);
  EXPECT_FALSE(ParseMatlabExtrinsic(in, "order.txt", 320, 240));
}

}  // namespace
}  // namespace mocap
