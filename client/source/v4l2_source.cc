#include "client/source/v4l2_source.h"

#include <fcntl.h>
#include <libv4l2.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <vector>

namespace mocap {
namespace {

struct Settings {
  std::string device;
  int width = 640, height = 480;
  double fps = 0;  // 0: the driver's default
};

int Xioctl(int fd, unsigned long request, void* arg) {
  int result;
  do {
    result = v4l2_ioctl(fd, request, arg);
  } while (result == -1 && errno == EINTR);
  return result;
}

class V4l2Source : public FrameSource {
 public:
  explicit V4l2Source(Settings settings) : settings_(std::move(settings)) {}
  ~V4l2Source() override { Close(); }

  Status Open();
  ReadResult Read(Frame* frame, std::string* error) override;
  Status Reopen() override {
    Close();
    return Open();
  }
  std::string Describe() const override { return "v4l2:" + settings_.device; }
  int width() const override { return width_; }
  int height() const override { return height_; }
  double frame_rate_hz() const override { return rate_hz_; }

 private:
  struct Buffer {
    void* start = MAP_FAILED;
    size_t length = 0;
  };
  Error Fail(const std::string& what) const {
    return Error{"Failed to " + what + " V4L2 device '" + settings_.device +
                 "': " + std::strerror(errno)};
  }
  Status SetFormat();
  Status StartStreaming();
  // Waits (at most kV4l2TimeoutMs) for a filled buffer and dequeues it.
  bool Dequeue(v4l2_buffer* buffer, std::string* error);
  void Close();
  cv::Mat ToGrey(const uint8_t* data, size_t bytes) const;

  Settings settings_;
  int fd_ = -1;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  uint32_t pixel_format_ = 0;
  int width_ = 0, height_ = 0, bytes_per_line_ = 0;
  double rate_hz_ = 0;
  uint64_t sequence_ = 0;
};

Status V4l2Source::Open() {
  // Plain open + QUERYCAP first, so that a file that is not a V4L2 device fails with our message
  // (libv4l2 would print its own), then hand the descriptor to libv4l2 for format conversion.
  const int fd = ::open(settings_.device.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return Fail("open");
  v4l2_capability capability{};
  int result;
  do {
    result = ::ioctl(fd, VIDIOC_QUERYCAP, &capability);
  } while (result == -1 && errno == EINTR);
  if (result < 0) {
    const Error error = Fail("query (VIDIOC_QUERYCAP)");
    ::close(fd);
    return error;
  }
  fd_ = v4l2_fd_open(fd, 0);
  if (fd_ < 0) {
    const Error error = Fail("wrap (libv4l2) the");
    ::close(fd);
    return error;
  }
  const uint32_t caps = (capability.capabilities & V4L2_CAP_DEVICE_CAPS) ? capability.device_caps
                                                                         : capability.capabilities;
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE) || !(caps & V4L2_CAP_STREAMING)) {
    errno = ENOTSUP;
    return Fail("use (no video capture with streaming)");
  }
  const Status format = SetFormat();
  if (!format.ok()) return format;
  return StartStreaming();
}

Status V4l2Source::SetFormat() {
  for (const uint32_t wanted : {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUV420, V4L2_PIX_FMT_YUYV}) {
    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    format.fmt.pix.width = static_cast<uint32_t>(settings_.width);
    format.fmt.pix.height = static_cast<uint32_t>(settings_.height);
    format.fmt.pix.pixelformat = wanted;
    format.fmt.pix.field = V4L2_FIELD_ANY;
    if (Xioctl(fd_, VIDIOC_S_FMT, &format) < 0) return Fail("set the format of (VIDIOC_S_FMT)");
    if (format.fmt.pix.pixelformat != wanted) continue;
    pixel_format_ = wanted;
    width_ = static_cast<int>(format.fmt.pix.width);
    height_ = static_cast<int>(format.fmt.pix.height);
    bytes_per_line_ = static_cast<int>(format.fmt.pix.bytesperline);
    if (bytes_per_line_ < width_ * (wanted == V4L2_PIX_FMT_YUYV ? 2 : 1)) {
      bytes_per_line_ = width_ * (wanted == V4L2_PIX_FMT_YUYV ? 2 : 1);
    }
    break;
  }
  if (pixel_format_ == 0) {
    errno = EINVAL;
    return Fail("get GREY, YUV420 or YUYV frames from");
  }
  if (settings_.fps > 0) {
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<uint32_t>(settings_.fps * 1000);
    // Not every camera lets the rate be set: keep its own rate then (read back below).
    Xioctl(fd_, VIDIOC_S_PARM, &parm);
  }
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && parm.parm.capture.timeperframe.numerator > 0) {
    rate_hz_ = static_cast<double>(parm.parm.capture.timeperframe.denominator) /
               parm.parm.capture.timeperframe.numerator;
  }
  return OkStatus();
}

Status V4l2Source::StartStreaming() {
  v4l2_requestbuffers request{};
  request.count = kV4l2Buffers;
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  if (Xioctl(fd_, VIDIOC_REQBUFS, &request) < 0) return Fail("request buffers (VIDIOC_REQBUFS) of");
  if (request.count < 2) {
    errno = ENOMEM;
    return Fail("get enough buffers from");
  }
  buffers_.assign(request.count, Buffer{});
  for (uint32_t i = 0; i < request.count; ++i) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = i;
    if (Xioctl(fd_, VIDIOC_QUERYBUF, &buffer) < 0)
      return Fail("query a buffer (VIDIOC_QUERYBUF) of");
    buffers_[i].length = buffer.length;
    buffers_[i].start =
        v4l2_mmap(nullptr, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, buffer.m.offset);
    if (buffers_[i].start == MAP_FAILED) return Fail("map a buffer of");
    if (Xioctl(fd_, VIDIOC_QBUF, &buffer) < 0) return Fail("queue a buffer (VIDIOC_QBUF) of");
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (Xioctl(fd_, VIDIOC_STREAMON, &type) < 0) return Fail("start streaming (VIDIOC_STREAMON) of");
  streaming_ = true;
  return OkStatus();
}

void V4l2Source::Close() {
  if (fd_ < 0) return;
  if (streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    Xioctl(fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const Buffer& buffer : buffers_) {
    if (buffer.start != MAP_FAILED) v4l2_munmap(buffer.start, buffer.length);
  }
  buffers_.clear();
  v4l2_close(fd_);
  fd_ = -1;
}

cv::Mat V4l2Source::ToGrey(const uint8_t* data, size_t bytes) const {
  const size_t needed = static_cast<size_t>(bytes_per_line_) * height_;
  if (bytes < needed) return {};
  const cv::Mat plane(height_, pixel_format_ == V4L2_PIX_FMT_YUYV ? 2 * width_ : width_, CV_8UC1,
                      const_cast<uint8_t*>(data), static_cast<size_t>(bytes_per_line_));
  if (pixel_format_ != V4L2_PIX_FMT_YUYV) return plane.clone();  // GREY, or YUV420's Y plane
  cv::Mat grey(height_, width_, CV_8UC1);
  for (int row = 0; row < height_; ++row) {
    const uint8_t* in = plane.ptr<uint8_t>(row);
    uint8_t* out = grey.ptr<uint8_t>(row);
    for (int col = 0; col < width_; ++col) out[col] = in[2 * col];  // Y0 U Y1 V
  }
  return grey;
}

bool V4l2Source::Dequeue(v4l2_buffer* buffer, std::string* error) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(kV4l2TimeoutMs);
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd descriptor{fd_, POLLIN, 0};
    const int ready = left.count() > 0 ? poll(&descriptor, 1, static_cast<int>(left.count())) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0 || (descriptor.revents & (POLLERR | POLLHUP | POLLNVAL))) {
      if (ready == 0) errno = ETIMEDOUT;
      if (ready > 0) errno = ENODEV;
      *error = Fail("wait for a frame from").message;
      return false;
    }
    *buffer = v4l2_buffer{};
    buffer->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer->memory = V4L2_MEMORY_MMAP;
    if (Xioctl(fd_, VIDIOC_DQBUF, buffer) == 0) return true;
    if (errno != EAGAIN) {
      *error = Fail("dequeue a frame (VIDIOC_DQBUF) from").message;
      return false;
    }
  }
}

ReadResult V4l2Source::Read(Frame* frame, std::string* error) {
  if (fd_ < 0 || !streaming_) {
    *error = Describe() + ": not open";
    return ReadResult::kError;
  }
  v4l2_buffer buffer{};
  if (!Dequeue(&buffer, error)) return ReadResult::kError;
  const int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::steady_clock::now().time_since_epoch())
                             .count();
  const bool monotonic =
      (buffer.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  const int64_t driver_ns = static_cast<int64_t>(buffer.timestamp.tv_sec) * 1000000000 +
                            static_cast<int64_t>(buffer.timestamp.tv_usec) * 1000;
  cv::Mat grey;
  if (buffer.index < buffers_.size()) {
    grey = ToGrey(static_cast<const uint8_t*>(buffers_[buffer.index].start), buffer.bytesused);
  }
  if (Xioctl(fd_, VIDIOC_QBUF, &buffer) < 0) {
    *error = Fail("queue a buffer (VIDIOC_QBUF) of").message;
    return ReadResult::kError;
  }
  if (grey.empty()) {
    *error = Describe() + ": short frame (" + std::to_string(buffer.bytesused) + " bytes)";
    return ReadResult::kError;
  }
  frame->image = std::move(grey);
  frame->sequence = sequence_++;
  frame->capture_t_ns = monotonic && driver_ns > 0 ? driver_ns : now_ns;
  return ReadResult::kFrame;
}

}  // namespace

StatusOr<std::unique_ptr<FrameSource>> OpenV4l2Source(const SourceUri& uri) {
  const Status keys = CheckQueryKeys(uri, {"width", "height", "fps"});
  if (!keys.ok()) return Error{keys.error()};
  const auto width = QueryNumber(uri, "width", 640, 16, 8192);
  const auto height = QueryNumber(uri, "height", 480, 16, 8192);
  const auto fps = QueryNumber(uri, "fps", 0, 0, 1000);
  for (const auto* value : {&width, &height, &fps}) {
    if (!value->ok()) return Error{value->error()};
  }
  Settings settings{uri.target, static_cast<int>(*width), static_cast<int>(*height), *fps};
  auto source = std::make_unique<V4l2Source>(settings);
  const Status opened = source->Open();
  if (!opened.ok()) return Error{opened.error()};
  return std::unique_ptr<FrameSource>(std::move(source));
}

}  // namespace mocap
