// Where a client's frames come from: a V4L2 webcam, a video file, an image sequence, or the
// synthetic camera that renders a recorded take through this client's calibration.
//
// URIs (see ../shared/INTERFACES.md):
//   v4l2:/dev/videoN[?width=W&height=H&fps=F]
//   video:FILE
//   images:PATTERN            (printf-style, e.g. dir/%04d.png)
//   synth:TAKE.c3d|TAKE.trc[?marker_mm=25&noise=0.2&dropout=0.1&seed=1&blur=0&wrong=0]
//
// Frames are 8-bit single-channel (grey) images; capture_t_ns is on the client's steady clock
// (CLOCK_MONOTONIC; for V4L2 the driver buffer's timestamp).
//
// Threading: a FrameSource is bound to one thread.
// Failure: OpenFrameSource returns an Error naming the URI and the reason; Read returns kError
// with a message (a V4L2 camera unplugged mid-run), after which the caller may Reopen().
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera.h"
#include "common/protocol/messages.h"
#include "common/util/status.h"

namespace mocap {

struct Frame {
  cv::Mat image;          // CV_8UC1
  uint64_t sequence = 0;  // frame number at the source, from 0
  int64_t capture_t_ns = 0;
};

enum class ReadResult { kFrame, kEnd, kError };

// A marker's name and where it is in the first frame: the synthetic camera's ground truth, or a
// user's init file.
struct NamedPixel {
  std::string name;
  Eigen::Vector2d pixel;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Fills `frame`; kEnd at the end of a file/take; kError with `error` set when the device fails.
  virtual ReadResult Read(Frame* frame, std::string* error) = 0;
  // Tries to open the device again after kError. Default: not supported.
  virtual Status Reopen() { return Error{Describe() + ": cannot be reopened"}; }
  virtual std::string Describe() const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Nominal frame rate (Hz), 0 if unknown.
  virtual double frame_rate_hz() const { return 0; }
  // Synthetic sources: the true first-frame pixel of every marker this camera sees, with the
  // take's marker names (in take order). Other sources: nullopt.
  virtual std::optional<std::vector<NamedPixel>> TrueInitialMarkers() const { return std::nullopt; }
  // Synthetic sources: every marker name of the take, in take order. Others: empty.
  virtual std::vector<std::string> MarkerNames() const { return {}; }
  // Synthetic sources: the exact projection of every take marker (MarkerNames order) in the frame
  // the last Read returned, nullopt where not in the image; whether it was drawn or hidden by the
  // dropout draw does not matter. Others, or before the first Read: empty.
  virtual std::vector<std::optional<Eigen::Vector2d>> TruePixels() const { return {}; }
  // Fault injection, a test path: called with each Frame2D just before it is sent. The synthetic
  // camera's wrong=P replaces some labelled points by wrong ones. Others: nothing.
  virtual void InjectFaults(protocol::Frame2D* /*frame*/) {}
  // What InjectFaults did so far, one line; empty when it injects nothing.
  virtual std::string FaultSummary() const { return ""; }
};

StatusOr<std::unique_ptr<FrameSource>> OpenFrameSource(const std::string& uri,
                                                       const Camera& calibration);

}  // namespace mocap
