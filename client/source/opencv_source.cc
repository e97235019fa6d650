#include "client/source/opencv_source.h"

#include <chrono>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

namespace mocap {
namespace {

int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class OpenCvSource : public FrameSource {
 public:
  OpenCvSource(std::string description, cv::VideoCapture capture, cv::Mat first, double rate_hz)
      : description_(std::move(description)),
        capture_(std::move(capture)),
        pending_(std::move(first)),
        rate_hz_(rate_hz),
        width_(pending_.cols),
        height_(pending_.rows) {}

  ReadResult Read(Frame* frame, std::string* error) override {
    cv::Mat image;
    if (!pending_.empty()) {
      image = pending_;
      pending_.release();
    } else if (!capture_.read(image) || image.empty()) {
      return ReadResult::kEnd;
    }
    if (image.cols != width_ || image.rows != height_) {
      *error = description_ + ": frame " + std::to_string(sequence_) + " is " +
               std::to_string(image.cols) + "x" + std::to_string(image.rows) + ", expected " +
               std::to_string(width_) + "x" + std::to_string(height_);
      return ReadResult::kError;
    }
    frame->image = ToGrey8(image);
    frame->sequence = sequence_++;
    frame->capture_t_ns = SteadyNowNs();
    return ReadResult::kFrame;
  }
  std::string Describe() const override { return description_; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  double frame_rate_hz() const override { return rate_hz_; }

 private:
  std::string description_;
  cv::VideoCapture capture_;
  cv::Mat pending_;  // the first frame, read at open to learn the size
  double rate_hz_;
  int width_, height_;
  uint64_t sequence_ = 0;
};

}  // namespace

cv::Mat ToGrey8(const cv::Mat& image) {
  cv::Mat depth8 = image;
  if (image.depth() == CV_16U) image.convertTo(depth8, CV_8U, 1.0 / 256);
  cv::Mat grey;
  switch (depth8.channels()) {
    case 3:
      cv::cvtColor(depth8, grey, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(depth8, grey, cv::COLOR_BGRA2GRAY);
      break;
    default:
      grey = depth8.clone();
      break;
  }
  return grey;
}

StatusOr<cv::VideoCapture> OpenVideoCapture(const SourceUri& uri) {
  const Status keys = CheckQueryKeys(uri, {});
  if (!keys.ok()) return Error{keys.error()};
  const bool images = uri.scheme == "images";
  if (!images && !std::filesystem::exists(uri.target)) {
    return Error{"source '" + uri.text + "': no such file"};
  }
  // Files go to FFmpeg, then OpenCV's own MJPEG reader; probing every backend (CAP_ANY) would
  // also wake camera backends (gphoto2, GStreamer) that log noise and leak on a bad file.
  cv::VideoCapture capture;
  const std::vector<int> backends = images ? std::vector<int>{cv::CAP_IMAGES}
                                           : std::vector<int>{cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG};
  for (const int backend : backends) {
    try {
      if (capture.open(uri.target, backend)) break;
    } catch (const cv::Exception& e) {
      return Error{"source '" + uri.text + "': OpenCV cannot open it: " + e.what()};
    }
  }
  if (!capture.isOpened()) {
    return Error{"source '" + uri.text + "': " +
                 (images ? "no image matches the pattern" : "OpenCV cannot read this file")};
  }
  return capture;
}

StatusOr<std::unique_ptr<FrameSource>> OpenOpenCvSource(const SourceUri& uri) {
  StatusOr<cv::VideoCapture> opened = OpenVideoCapture(uri);
  if (!opened.ok()) return Error{opened.error()};
  cv::VideoCapture capture = std::move(*opened);
  cv::Mat first;
  if (!capture.read(first) || first.empty()) {
    return Error{"source '" + uri.text + "': cannot read the first frame"};
  }
  const double rate = capture.get(cv::CAP_PROP_FPS);
  return std::unique_ptr<FrameSource>(std::make_unique<OpenCvSource>(
      uri.text, std::move(capture), std::move(first), rate > 0 && rate < 1e4 ? rate : 0));
}

}  // namespace mocap
