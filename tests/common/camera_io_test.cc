#include "common/camera/camera_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

const char* kValidYaml = R"(%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 510., 240., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -0.1, 0.01, 0., 0., 0. ]
rotation: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
translation: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0.1, 0.2, 3. ]
units: m
rms: 0.25
)";

std::string Without(const std::string& text, const std::string& key) {
  std::string out;
  std::istringstream in(text);
  std::string line;
  bool skipping = false;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) {
      skipping = true;
      continue;
    }
    if (skipping && line.rfind("   ", 0) == 0) continue;
    skipping = false;
    out += line + "\n";
  }
  return out;
}

TEST(CameraIo, ReadsAllKeys) {
  const auto cam = ReadCameraFromString(kValidYaml, "cam.yaml");
  ASSERT_TRUE(cam) << cam.error();
  EXPECT_EQ(cam->image_width, 640);
  EXPECT_EQ(cam->image_height, 480);
  EXPECT_DOUBLE_EQ(cam->intrinsics.fy, 510);
  EXPECT_DOUBLE_EQ(cam->distortion.k1, -0.1);
  EXPECT_DOUBLE_EQ(cam->translation_cam_from_world.z(), 3);
  EXPECT_EQ(cam->units, LengthUnit::kMetre);
  ASSERT_TRUE(cam->rms_px);
  EXPECT_DOUBLE_EQ(*cam->rms_px, 0.25);
}

TEST(CameraIo, RoundTripThroughFile) {
  Camera cam = testing::LookAtCamera({4, 2, 2}, {0, 0, 1}, 610, {-0.2, 0.05, 0.001, 0.002, 0});
  cam.units = LengthUnit::kMillimetre;
  cam.translation_cam_from_world *= 1000;
  cam.rms_px = 0.31;
  const std::string path = ::testing::TempDir() + "/roundtrip_cam.yaml";
  ASSERT_TRUE(WriteCameraFile(path, cam));
  const auto back = ReadCameraFile(path);
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back->units, LengthUnit::kMillimetre);
  EXPECT_NEAR((back->ProjectionMatrix() - cam.ProjectionMatrix()).norm(), 0, 1e-9);
  EXPECT_DOUBLE_EQ(back->distortion.p2, 0.002);
  EXPECT_EQ(CameraNameFromPath(path), "roundtrip_cam");
}

TEST(CameraIoBadInput, MissingKeyNamesFileAndKey) {
  for (const char* key : {"image_width", "camera_matrix", "distortion_coefficients", "rotation",
                          "translation"}) {
    const auto cam = ReadCameraFromString(Without(kValidYaml, key), "rig/cam3.yaml");
    ASSERT_FALSE(cam) << key;
    EXPECT_NE(cam.error().find("rig/cam3.yaml"), std::string::npos) << cam.error();
    EXPECT_NE(cam.error().find(key), std::string::npos) << cam.error();
  }
}

TEST(CameraIoBadInput, MalformedValues) {
  std::string text = kValidYaml;
  text.replace(text.find("rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0."), 7, "rows: 1");
  auto cam = ReadCameraFromString(text, "c.yaml");
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("rotation"), std::string::npos) << cam.error();

  text = kValidYaml;
  text.replace(text.find("image_width: 640"), 16, "image_width: -5");
  cam = ReadCameraFromString(text, "c.yaml");
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("image_width"), std::string::npos);

  text = kValidYaml;
  text.replace(text.find("units: m"), 8, "units: furlong");
  cam = ReadCameraFromString(text, "c.yaml");
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("units"), std::string::npos);

  text = kValidYaml;
  text.replace(text.find("[ 1., 0., 0., 0., 1."), 20, "[ 2., 0., 0., 0., 1.");
  cam = ReadCameraFromString(text, "c.yaml");
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("not a rotation"), std::string::npos) << cam.error();
}

TEST(CameraIoBadInput, GarbageAndMissingFile) {
  auto cam = ReadCameraFromString("{{{ this is : not [ yaml", "junk.yaml");
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("junk.yaml"), std::string::npos);
  cam = ReadCameraFile("/nonexistent/cam9.yaml");
  ASSERT_FALSE(cam);
  EXPECT_NE(cam.error().find("/nonexistent/cam9.yaml"), std::string::npos);
}

TEST(CameraIo, ReadRigSortedByName) {
  const std::string dir = ::testing::TempDir() + "/rig_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const char* name : {"cam1", "cam0", "cam2"})
    ASSERT_TRUE(WriteCameraFile(dir + "/" + name + ".yaml",
                                testing::LookAtCamera({4, 0, 2}, {0, 0, 1})));
  const auto rig = ReadRig(dir);
  ASSERT_TRUE(rig) << rig.error();
  ASSERT_EQ(rig->size(), 3u);
  EXPECT_EQ((*rig)[0].name, "cam0");
  EXPECT_EQ((*rig)[2].name, "cam2");
  EXPECT_FALSE(ReadRig(dir + "/nope"));
}

}  // namespace
}  // namespace mocap
