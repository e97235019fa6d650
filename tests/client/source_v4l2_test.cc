#include <gtest/gtest.h>

#include <filesystem>

#include "client/source/frame_source.h"
#include "client/source/v4l2_source.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

const Camera kAnyCamera = testing::LookAtCamera({0, -5, 1}, {0, 0, 1});

TEST(V4l2Source, MissingDeviceGivesClearError) {
  auto source = OpenFrameSource("v4l2:/dev/video97", kAnyCamera);
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error(), "Failed to open V4L2 device '/dev/video97': No such file or directory");
}

TEST(V4l2Source, NotACameraGivesClearError) {
  auto source = OpenFrameSource("v4l2:/dev/null", kAnyCamera);
  ASSERT_FALSE(source.ok());
  EXPECT_EQ(source.error(),
            "Failed to query (VIDIOC_QUERYCAP) V4L2 device '/dev/null': Inappropriate ioctl for "
            "device");
}

TEST(V4l2Source, BadOptions) {
  auto source = OpenFrameSource("v4l2:/dev/video0?widht=640", kAnyCamera);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.error().find("unknown option 'widht'"), std::string::npos) << source.error();
  source = OpenFrameSource("v4l2:/dev/video0?fps=-3", kAnyCamera);
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.error().find("fps='-3'"), std::string::npos) << source.error();
}

TEST(V4l2SourceHardware, ReadsFramesFromVideo0) {
  if (!std::filesystem::exists("/dev/video0")) {
    GTEST_SKIP() << "no V4L2 camera at /dev/video0 (hardware test)";
  }
  auto source = OpenFrameSource("v4l2:/dev/video0?width=640&height=480", kAnyCamera);
  ASSERT_TRUE(source.ok()) << source.error();
  Frame frame;
  std::string error;
  int64_t last_t_ns = 0;
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ((*source)->Read(&frame, &error), ReadResult::kFrame) << error;
    EXPECT_EQ(frame.image.type(), CV_8UC1);
    EXPECT_EQ(frame.image.cols, (*source)->width());
    EXPECT_EQ(frame.image.rows, (*source)->height());
    EXPECT_GT(frame.capture_t_ns, last_t_ns);
    last_t_ns = frame.capture_t_ns;
  }
  ASSERT_TRUE((*source)->Reopen().ok());
  EXPECT_EQ((*source)->Read(&frame, &error), ReadResult::kFrame) << error;
}

}  // namespace
}  // namespace mocap
