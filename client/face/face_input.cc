#include "client/face/face_input.h"

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "client/source/opencv_source.h"
#include "client/source/source_uri.h"

namespace mocap {
namespace {

double SteadyNowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

StatusOr<int> DeviceIndex(const SourceUri& uri) {
  const std::string prefix = "/dev/video";
  if (uri.target.rfind(prefix, 0) != 0 || uri.target.size() == prefix.size()) {
    return Error{"source '" + uri.text + "': expected v4l2:/dev/videoN"};
  }
  try {
    size_t used = 0;
    const int index = std::stoi(uri.target.substr(prefix.size()), &used);
    if (used + prefix.size() != uri.target.size() || index < 0) throw std::invalid_argument("");
    return index;
  } catch (const std::exception&) {
    return Error{"source '" + uri.text + "': expected v4l2:/dev/videoN"};
  }
}

StatusOr<cv::VideoCapture> OpenCamera(const SourceUri& uri) {
  if (Status keys = CheckQueryKeys(uri, {"width", "height", "fps"}); !keys.ok()) {
    return Error{keys.error()};
  }
  StatusOr<int> index = DeviceIndex(uri);
  if (!index.ok()) return Error{index.error()};
  cv::VideoCapture capture(*index, cv::CAP_V4L2);
  if (!capture.isOpened()) return Error{"source '" + uri.text + "': cannot open the camera"};
  const std::pair<const char*, int> properties[] = {{"width", cv::CAP_PROP_FRAME_WIDTH},
                                                    {"height", cv::CAP_PROP_FRAME_HEIGHT},
                                                    {"fps", cv::CAP_PROP_FPS}};
  for (const auto& [key, property] : properties) {
    StatusOr<double> value = QueryNumber(uri, key, 0, 0, 1e5);
    if (!value.ok()) return Error{value.error()};
    if (*value > 0) capture.set(property, *value);
  }
  return capture;
}

}  // namespace

StatusOr<std::unique_ptr<FaceInput>> FaceInput::Open(const std::string& text, double fps_hint) {
  StatusOr<SourceUri> uri = ParseSourceUri(text);
  if (!uri.ok()) return Error{uri.error()};
  const bool live = uri->scheme == "v4l2";
  if (!live && uri->scheme != "video" && uri->scheme != "images") {
    return Error{"source '" + text + "': mocap-face reads video:, images: or v4l2: sources"};
  }
  StatusOr<cv::VideoCapture> capture = live ? OpenCamera(*uri) : OpenVideoCapture(*uri);
  if (!capture.ok()) return Error{capture.error()};
  double fps = fps_hint;
  if (fps <= 0 && uri->scheme == "video") fps = capture->get(cv::CAP_PROP_FPS);
  if (!(fps > 0 && fps < 1e4)) fps = 30;
  return std::unique_ptr<FaceInput>(new FaceInput(text, std::move(*capture), live, fps));
}

bool FaceInput::Read(cv::Mat* bgr, double* time_s) {
  cv::Mat image;
  if (!capture_.read(image) || image.empty()) return false;
  if (image.channels() == 1) {
    cv::cvtColor(image, *bgr, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, *bgr, cv::COLOR_BGRA2BGR);
  } else {
    *bgr = image;
  }
  double t = static_cast<double>(frames_read_) / fps_;
  if (live_) {
    const double now = SteadyNowS();
    if (frames_read_ == 0) start_s_ = now;
    t = now - start_s_;
  } else if (uri_.rfind("video:", 0) == 0) {
    const double pos_s = capture_.get(cv::CAP_PROP_POS_MSEC) / 1000.0;
    if (frames_read_ == 0) start_s_ = pos_s;
    if (frames_read_ > 0 && pos_s - start_s_ > last_time_s_) t = pos_s - start_s_;
  }
  if (frames_read_ > 0 && t <= last_time_s_) t = last_time_s_ + 1.0 / fps_;
  last_time_s_ = t;
  ++frames_read_;
  *time_s = t;
  return true;
}

}  // namespace mocap
