// Colour frames for mocap-face (the client's FrameSource gives grey frames; CamShift needs hue).
//
// URIs: video:FILE (FFmpeg, then OpenCV's MJPEG reader), images:PATTERN (printf pattern such as
// shot_%04d.png, OpenCV's image-sequence reader), v4l2:/dev/videoN (OpenCV's V4L2 backend, device
// index N; the query keys width, height and fps are requested from the camera).
// Timestamps (seconds, the first frame at 0): video files use CAP_PROP_POS_MSEC when it increases,
// else frame / fps; image sequences frame / fps (fps from --fps, 30 when not given); cameras
// the steady clock at each read.
// Threading: one instance per thread.
// Failure: Open returns an Error naming the URI (unknown scheme, missing file, nothing readable).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "common/util/status.h"

namespace mocap {

class FaceInput {
 public:
  // `fps_hint`: the rate of image sequences (and files without one); 0 = the source's, else 30.
  static StatusOr<std::unique_ptr<FaceInput>> Open(const std::string& uri, double fps_hint);

  // The next BGR frame and its time; false at the end of the source.
  bool Read(cv::Mat* bgr, double* time_s);
  std::string Describe() const { return uri_; }

 private:
  FaceInput(std::string uri, cv::VideoCapture capture, bool live, double fps)
      : uri_(std::move(uri)), capture_(std::move(capture)), live_(live), fps_(fps) {}

  std::string uri_;
  cv::VideoCapture capture_;
  bool live_;
  double fps_;
  int64_t frames_read_ = 0;
  double last_time_s_ = -1;
  double start_s_ = 0;
};

}  // namespace mocap
