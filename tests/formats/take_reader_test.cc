#include "common/formats/take_reader.h"

#include <gtest/gtest.h>

namespace mocap {
namespace {

const std::string kTakes = MOCAP_SOURCE_DIR "/data/takes/";

TEST(ReadTakeFile, DispatchesOnExtension) {
  const auto c3d = ReadTakeFile(kTakes + "07_01.c3d");
  ASSERT_TRUE(c3d.ok()) << c3d.error();
  EXPECT_EQ(c3d->marker_count(), 41);
  EXPECT_EQ(c3d->up_axis, UpAxis::kZ);
  const auto trc = ReadTakeFile(kTakes + "markers_walk.trc");
  ASSERT_TRUE(trc.ok()) << trc.error();
  EXPECT_EQ(trc->frame_count(), 238);
  EXPECT_EQ(trc->up_axis, UpAxis::kY);
}

TEST(ReadTakeFile, UnknownExtensionAndMissingFile) {
  const auto bvh = ReadTakeFile(kTakes + "131_01.bvh");
  ASSERT_FALSE(bvh.ok());
  EXPECT_NE(bvh.error().find("131_01.bvh: unknown take format"), std::string::npos);
  const auto missing = ReadTakeFile("/nonexistent/TAKE.C3D");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("/nonexistent/TAKE.C3D: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace mocap
