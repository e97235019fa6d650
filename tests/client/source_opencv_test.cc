#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "client/source/frame_source.h"
#include "client/source/opencv_source.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() / ("mocap_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string operator/(const std::string& file) const { return (path_ / file).string(); }

 private:
  fs::path path_;
};

// A grey test frame with a bright disc moving with `i` and a gradient background.
cv::Mat TestFrame(int i, int width = 320, int height = 240) {
  cv::Mat image(height, width, CV_8UC1);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) image.at<uchar>(r, c) = static_cast<uchar>((r + c + 7 * i) / 4);
  }
  cv::circle(image, {40 + 20 * i, 100 + 5 * i}, 15, cv::Scalar(255), cv::FILLED);
  return image;
}

const Camera kAnyCamera = testing::LookAtCamera({0, -5, 1}, {0, 0, 1});

TEST(ImageSequenceSource, RoundTrip) {
  TempDir dir("images");
  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%04d.png", i);
    cv::Mat bgr;
    cv::cvtColor(TestFrame(i), bgr, cv::COLOR_GRAY2BGR);  // colour files become grey
    ASSERT_TRUE(cv::imwrite(dir / name, i % 2 ? bgr : TestFrame(i)));
  }
  auto source = OpenFrameSource("images:" + (dir / "%04d.png"), kAnyCamera);
  ASSERT_TRUE(source.ok()) << source.error();
  EXPECT_EQ((*source)->width(), 320);
  EXPECT_EQ((*source)->height(), 240);
  Frame frame;
  std::string error;
  for (int i = 0; i < 5; ++i) {
    ASSERT_EQ((*source)->Read(&frame, &error), ReadResult::kFrame) << i << " " << error;
    ASSERT_EQ(frame.image.type(), CV_8UC1);
    EXPECT_EQ(frame.sequence, static_cast<uint64_t>(i));
    EXPECT_EQ(cv::norm(frame.image, TestFrame(i), cv::NORM_INF), 0) << i;  // PNG is lossless
  }
  EXPECT_EQ((*source)->Read(&frame, &error), ReadResult::kEnd);
  EXPECT_FALSE((*source)->TrueInitialMarkers().has_value());
}

TEST(VideoFileSource, MjpgAviRoundTrip) {
  TempDir dir("video");
  const std::string path = dir / "take.avi";
  {
    cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, {320, 240},
                           false);
    ASSERT_TRUE(writer.isOpened());
    for (int i = 0; i < 10; ++i) writer.write(TestFrame(i));
  }
  auto source = OpenFrameSource("video:" + path, kAnyCamera);
  ASSERT_TRUE(source.ok()) << source.error();
  EXPECT_EQ((*source)->width(), 320);
  EXPECT_EQ((*source)->height(), 240);
  EXPECT_NEAR((*source)->frame_rate_hz(), 25, 1e-6);
  Frame frame;
  std::string error;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ((*source)->Read(&frame, &error), ReadResult::kFrame) << i << " " << error;
    ASSERT_EQ(frame.image.type(), CV_8UC1);
    EXPECT_EQ(frame.sequence, static_cast<uint64_t>(i));
    // MJPEG is lossy: compare the mean error and where the disc is.
    EXPECT_LT(cv::norm(frame.image, TestFrame(i), cv::NORM_L1) / frame.image.total(), 2.0) << i;
    const cv::Moments moments = cv::moments(frame.image > 200, true);
    EXPECT_NEAR(moments.m10 / moments.m00, 40 + 20 * i, 0.5);
    EXPECT_NEAR(moments.m01 / moments.m00, 100 + 5 * i, 0.5);
  }
  EXPECT_EQ((*source)->Read(&frame, &error), ReadResult::kEnd);
}

TEST(OpenCvSourceBadInput, MissingFilesNameTheUri) {
  auto video = OpenFrameSource("video:/nonexistent/take.avi", kAnyCamera);
  ASSERT_FALSE(video.ok());
  EXPECT_EQ(video.error(), "source 'video:/nonexistent/take.avi': no such file");
  auto images = OpenFrameSource("images:/nonexistent/%04d.png", kAnyCamera);
  ASSERT_FALSE(images.ok());
  EXPECT_NE(images.error().find("source 'images:/nonexistent/%04d.png': "), std::string::npos)
      << images.error();
  TempDir dir("notvideo");
  const std::string path = dir / "junk.avi";
  FILE* junk = std::fopen(path.c_str(), "wb");
  ASSERT_NE(junk, nullptr);
  std::fputs("this is not a video", junk);
  std::fclose(junk);
  auto not_video = OpenFrameSource("video:" + path, kAnyCamera);
  ASSERT_FALSE(not_video.ok());
  EXPECT_NE(not_video.error().find("source 'video:" + path + "'"), std::string::npos);
}

TEST(ToGrey8, ConvertsDepthsAndChannels) {
  cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(10, 20, 30));
  EXPECT_EQ(ToGrey8(bgr).type(), CV_8UC1);
  EXPECT_NEAR(ToGrey8(bgr).at<uchar>(0, 0), 0.114 * 10 + 0.587 * 20 + 0.299 * 30, 1);
  cv::Mat deep(2, 2, CV_16UC1, cv::Scalar(256 * 100));
  EXPECT_EQ(ToGrey8(deep).at<uchar>(1, 1), 100);
}

}  // namespace
}  // namespace mocap
