// Frame sources read through OpenCV (cv::VideoCapture): `video:FILE` (through OpenCV's FFmpeg
// backend, else its built-in MJPEG .avi reader) and `images:PATTERN` (printf-style pattern,
// e.g. dir/%04d.png, read with cv::CAP_IMAGES from the first matching index).
//
// Frames are converted to 8-bit grey (BGR/BGRA -> grey; 16-bit scaled down by 256).
// Frame.sequence counts frames read from 0; capture_t_ns is the steady clock when read.
// Threading: bound to one thread.
// Failure: Open returns an Error naming the URI when the file/pattern cannot be opened or its
// first frame cannot be read; Read returns kEnd at the end of the file.
#pragma once

#include <memory>
#include <opencv2/videoio.hpp>
#include <string>

#include "client/source/frame_source.h"
#include "client/source/source_uri.h"

namespace mocap {

StatusOr<std::unique_ptr<FrameSource>> OpenOpenCvSource(const SourceUri& uri);

// The cv::VideoCapture of a `video:` or `images:` URI, opened (no frame read yet); also used by
// the facial mode's colour input. Error names the URI.
StatusOr<cv::VideoCapture> OpenVideoCapture(const SourceUri& uri);

// 8-bit single-channel copy of any 1/3/4-channel 8- or 16-bit image.
cv::Mat ToGrey8(const cv::Mat& image);

}  // namespace mocap
