// The wire codec: Message <-> bytes. Pure functions, no sockets (docs/protocol.md has the layout).
//
// A frame is a 12-byte header then the payload, little-endian, fixed-width:
//   magic "MOCP" (4 bytes) | version u16 | type u16 | payload length u32 | payload
// Decode() looks at the front of a byte buffer and says: a complete message (and how many bytes
// it used), need more bytes, or bad (with the reason and, for a version mismatch, the peer's
// version). Every length and count is checked against the limits below (and against the bytes
// actually present) before anything is allocated; the header alone is enough to reject an
// oversized, unknown or wrong-version frame, so a caller never buffers a bad payload.
//
// Units: as in messages.h (pixels, int64 ns). Calibration carries the camera in its own units.
// Threading: pure functions, reentrant. Failure: never throws on data; kBad carries a reason.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/markers/marker_set.h"
#include "common/protocol/messages.h"

namespace mocap::protocol {

constexpr uint8_t kMagic[4] = {'M', 'O', 'C', 'P'};
constexpr size_t kHeaderBytes = 12;

// Limits (checked by the decoder; the encoder refuses messages that break them).
constexpr uint32_t kMaxPayloadBytes = 1u << 20;        // 1 MiB
constexpr uint32_t kMaxPointsPerFrame = 4096;
constexpr uint32_t kMaxMarkerNames = kMaxMarkers;      // 1024
constexpr uint32_t kMaxNameBytes = kMaxMarkerNameLength;  // 64: client and marker names
constexpr uint32_t kMaxBones = 4096;
constexpr uint32_t kMaxTokenBytes = 256;
constexpr uint32_t kMaxTextBytes = 1024;               // Status / Error text
constexpr int kMaxImageSide = 32768;                   // pixels
constexpr size_t kPointBytes = 24;                     // i32 index, f64 x, f64 y, f32 area

enum class DecodeStatus { kComplete, kNeedMore, kBad };

struct DecodeResult {
  DecodeStatus status = DecodeStatus::kNeedMore;
  Message message;             // valid when kComplete
  size_t bytes_consumed = 0;   // header + payload, when kComplete
  // When kBad: a human-readable reason and the Error code to reply with.
  std::string error;
  ErrorCode error_code = ErrorCode::kMalformed;
  uint16_t peer_version = 0;   // the version in the header (meaningful for kVersionMismatch)
};

// Decodes the first frame of data[0, size). kNeedMore as long as what is there is a valid prefix.
DecodeResult Decode(const uint8_t* data, size_t size);
inline DecodeResult Decode(const std::vector<uint8_t>& bytes) {
  return Decode(bytes.data(), bytes.size());
}

// Appends the frame of `message` to `out`. Returns false (appending nothing) when the message
// breaks a limit (a name too long, too many points, ...), with the reason in `error` if given.
bool EncodeTo(const Message& message, std::vector<uint8_t>* out, std::string* error = nullptr);
// The frame of `message`; empty when it breaks a limit.
std::vector<uint8_t> Encode(const Message& message);

MessageType TypeOf(const Message& message);
const char* MessageTypeName(MessageType type);
const char* ErrorCodeName(ErrorCode code);

}  // namespace mocap::protocol
