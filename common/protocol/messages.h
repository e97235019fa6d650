// The messages of the wire protocol (docs/protocol.md has the byte layout and limits).
// Times are int64 nanoseconds; pixels are doubles in the image frame of camera.h (distorted, as
// measured). These structs carry no invariants of their own: the codec (protocol/codec.h)
// checks every limit when decoding untrusted bytes.
#pragma once

#include <climits>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"

namespace mocap::protocol {

constexpr uint16_t kProtocolVersion = 2;  // 2: Frame2D marker index -2 (kMerged)

enum class MessageType : uint16_t {
  kHello = 1,
  kCalibration = 2,
  kMarkerSet = 3,
  kFrame2D = 4,
  kEndOfStream = 5,
  kTimeSyncRequest = 6,
  kTimeSyncReply = 7,
  kStatus = 8,
  kError = 9,
  kControl = 10,
};

struct Hello {
  std::string client_name;  // e.g. "cam0"; the server and takes know the camera by it
  uint32_t camera_id = 0;
  uint16_t protocol_version = kProtocolVersion;
  std::string access_token;  // empty when none
};

struct Calibration {
  Camera camera;
};

struct MarkerSetMessage {
  MarkerSet marker_set;
};

constexpr int32_t kUnlabeled = -1;
// A blob that the camera's 2D tracker saw two or more of its markers merge on: it measures none
// of them alone (the server may still use it for them together).
constexpr int32_t kMerged = -2;

struct Point2D {
  int32_t marker_index = kUnlabeled;  // index into the marker set, kUnlabeled or kMerged
  double x = 0, y = 0;                // pixels (distorted, as measured)
  float area_px = 0;                  // blob area in pixels; 0: a given position (below)
};

// A labelled point of area 0 is where the marker was given (the user's click, or the synthetic
// truth), not a blob: a naming camera sends one, in the frame it was named in, for each named
// marker that shares a blob with another (the blob itself comes as kMerged). It names the
// marker; it measures nothing.
inline bool IsGivenPosition(const Point2D& point) {
  return point.marker_index >= 0 && point.area_px == 0.0f;
}

struct Frame2D {
  uint32_t camera_id = 0;
  uint64_t sequence = 0;     // frame number at the source, from 0
  int64_t capture_t_ns = 0;  // capture time on the client's steady clock
  std::vector<Point2D> points;
};

struct EndOfStream {
  uint64_t frames_sent = 0;
};

// NTP-style: the client stamps t0 (its clock) on the request; the server replies with t0, t1
// (receive, server clock) and t2 (send, server clock); the client stamps t3 on receipt.
// The client also reports its current estimate (from earlier replies) so that the server can map
// capture times to its own clock: offset = server clock minus client clock.
constexpr int64_t kNoEstimate = INT64_MIN;
struct TimeSyncRequest {
  int64_t client_send_t_ns = 0;
  int64_t offset_estimate_ns = kNoEstimate;      // kNoEstimate until the first reply
  int64_t round_trip_estimate_ns = kNoEstimate;  // of the reply the estimate came from
};
struct TimeSyncReply {
  int64_t client_send_t_ns = 0;
  int64_t server_receive_t_ns = 0;
  int64_t server_send_t_ns = 0;
};

enum class StatusCode : uint16_t {
  kOk = 0,
  kMarkerSetAlreadyInitialized = 1,  // `text` names the camera that initialized it
  kInfo = 2,
};
struct StatusMessage {
  StatusCode code = StatusCode::kOk;
  std::string text;
};

enum class ErrorCode : uint16_t {
  kVersionMismatch = 1,
  kBadToken = 2,
  kMalformed = 3,
  kOutOfOrder = 4,
  kTooManyClients = 5,
  kInternal = 6,
};
struct ErrorMessage {
  ErrorCode code = ErrorCode::kMalformed;
  std::string text;  // human-readable reason
};

enum class ControlCommand : uint16_t { kStartRecording = 1, kStopRecording = 2 };
struct Control {
  ControlCommand command = ControlCommand::kStartRecording;
};

using Message = std::variant<Hello, Calibration, MarkerSetMessage, Frame2D, EndOfStream,
                             TimeSyncRequest, TimeSyncReply, StatusMessage, ErrorMessage, Control>;

}  // namespace mocap::protocol
