// A webcam through V4L2: `v4l2:/dev/videoN[?width=W&height=H&fps=F]`.
// width/height (default 640x480) and fps are requests: the driver may pick the nearest mode it
// has, and width()/height()/frame_rate_hz() report what it chose.
//
// Opened with libv4l2 (v4l2_open / v4l2_ioctl / v4l2_mmap), which converts YUYV, MJPEG and other
// camera formats in user space, so every UVC webcam works. The source asks for GREY and, failing
// that, planar YUV420 (libv4l converts to it), whose Y plane is the grey image; YUYV is also
// accepted. Memory-mapped streaming with kV4l2Buffers buffers (REQBUFS/QBUF/DQBUF/STREAMON).
// Frame.capture_t_ns comes from the driver buffer (v4l2_buffer.timestamp, CLOCK_MONOTONIC, the
// same clock as std::chrono::steady_clock on Linux); if the driver does not say its timestamps
// are monotonic, the steady clock at dequeue is used instead. Frame.sequence counts from 0.
// Threading: bound to one thread.
// Failure: every error is built from errno and names the device, e.g. "Failed to open V4L2
// device '/dev/video0': No such file or directory". Read returns kError when the camera is
// unplugged or stalls (no frame within kV4l2TimeoutMs); Reopen() closes and opens it again.
#pragma once

#include <memory>
#include <string>

#include "client/source/frame_source.h"
#include "client/source/source_uri.h"

namespace mocap {

constexpr int kV4l2Buffers = 4;
constexpr int kV4l2TimeoutMs = 2000;

StatusOr<std::unique_ptr<FrameSource>> OpenV4l2Source(const SourceUri& uri);

}  // namespace mocap
