#include "common/protocol/codec.h"

#include <sstream>

#include "common/protocol/payloads.h"
#include "common/protocol/wire.h"

namespace mocap::protocol {
namespace {

constexpr uint16_t kLastType = static_cast<uint16_t>(MessageType::kControl);

DecodeResult Bad(const std::string& reason, ErrorCode code = ErrorCode::kMalformed) {
  DecodeResult result;
  result.status = DecodeStatus::kBad;
  result.error = reason;
  result.error_code = code;
  return result;
}

template <typename T>
DecodeResult DecodeAs(ByteReader& payload, size_t frame_bytes) {
  T message;
  std::string error;
  if (!payloads::Decode(payload, &message, &error)) return Bad(error);
  if (payload.remaining() != 0) {
    std::ostringstream oss;
    oss << MessageTypeName(TypeOf(Message{message})) << ": " << payload.remaining()
        << " bytes left over after the payload";
    return Bad(oss.str());
  }
  DecodeResult result;
  result.status = DecodeStatus::kComplete;
  result.message = std::move(message);
  result.bytes_consumed = frame_bytes;
  return result;
}

DecodeResult DecodePayload(MessageType type, ByteReader& payload, size_t frame_bytes) {
  switch (type) {
    case MessageType::kHello: return DecodeAs<Hello>(payload, frame_bytes);
    case MessageType::kCalibration: return DecodeAs<Calibration>(payload, frame_bytes);
    case MessageType::kMarkerSet: return DecodeAs<MarkerSetMessage>(payload, frame_bytes);
    case MessageType::kFrame2D: return DecodeAs<Frame2D>(payload, frame_bytes);
    case MessageType::kEndOfStream: return DecodeAs<EndOfStream>(payload, frame_bytes);
    case MessageType::kTimeSyncRequest: return DecodeAs<TimeSyncRequest>(payload, frame_bytes);
    case MessageType::kTimeSyncReply: return DecodeAs<TimeSyncReply>(payload, frame_bytes);
    case MessageType::kStatus: return DecodeAs<StatusMessage>(payload, frame_bytes);
    case MessageType::kError: return DecodeAs<ErrorMessage>(payload, frame_bytes);
    case MessageType::kControl: return DecodeAs<Control>(payload, frame_bytes);
  }
  return Bad("unknown message type");
}

}  // namespace

DecodeResult Decode(const uint8_t* data, size_t size) {
  // Reject garbage as soon as the first bytes disagree with the magic.
  for (size_t i = 0; i < 4 && i < size; ++i) {
    if (data[i] != kMagic[i]) {
      std::ostringstream oss;
      oss << "bad magic: byte " << i << " is 0x" << std::hex << int{data[i]}
          << ", a frame starts with \"MOCP\"";
      return Bad(oss.str());
    }
  }
  if (size < kHeaderBytes) return {};
  ByteReader header(data + 4, kHeaderBytes - 4);
  uint16_t version = 0, type = 0;
  uint32_t length = 0;
  header.Get(&version);
  header.Get(&type);
  header.Get(&length);
  if (version != kProtocolVersion) {
    std::ostringstream oss;
    oss << "protocol version mismatch: peer speaks version " << version << ", this side speaks "
        << kProtocolVersion;
    DecodeResult result = Bad(oss.str(), ErrorCode::kVersionMismatch);
    result.peer_version = version;
    return result;
  }
  if (type < 1 || type > kLastType) return Bad("unknown message type " + std::to_string(type));
  if (length > kMaxPayloadBytes) {
    std::ostringstream oss;
    oss << MessageTypeName(static_cast<MessageType>(type)) << ": payload of " << length
        << " bytes exceeds the limit of " << kMaxPayloadBytes;
    return Bad(oss.str());
  }
  if (size - kHeaderBytes < length) return {};
  ByteReader payload(data + kHeaderBytes, length);
  DecodeResult result =
      DecodePayload(static_cast<MessageType>(type), payload, kHeaderBytes + length);
  result.peer_version = version;
  return result;
}

bool EncodeTo(const Message& message, std::vector<uint8_t>* out, std::string* error) {
  const size_t start = out->size();
  ByteWriter w(out);
  for (uint8_t b : kMagic) w.Put(b);
  w.Put(kProtocolVersion);
  w.Put(static_cast<uint16_t>(TypeOf(message)));
  w.Put(uint32_t{0});  // patched below
  std::string reason;
  const bool ok = std::visit([&](const auto& m) { return payloads::Encode(m, w, &reason); },
                             message);
  const size_t length = out->size() - start - kHeaderBytes;
  if (!ok || length > kMaxPayloadBytes) {
    out->resize(start);
    if (error) *error = ok ? "payload exceeds the limit of 1 MiB" : reason;
    return false;
  }
  w.PatchU32(start + 8, static_cast<uint32_t>(length));
  return true;
}

std::vector<uint8_t> Encode(const Message& message) {
  std::vector<uint8_t> out;
  EncodeTo(message, &out);
  return out;
}

MessageType TypeOf(const Message& message) {
  // The variant's alternatives are in MessageType order, starting at 1.
  return static_cast<MessageType>(message.index() + 1);
}

const char* MessageTypeName(MessageType type) {
  switch (type) {
    case MessageType::kHello: return "Hello";
    case MessageType::kCalibration: return "Calibration";
    case MessageType::kMarkerSet: return "MarkerSet";
    case MessageType::kFrame2D: return "Frame2D";
    case MessageType::kEndOfStream: return "EndOfStream";
    case MessageType::kTimeSyncRequest: return "TimeSyncRequest";
    case MessageType::kTimeSyncReply: return "TimeSyncReply";
    case MessageType::kStatus: return "Status";
    case MessageType::kError: return "Error";
    case MessageType::kControl: return "Control";
  }
  return "unknown";
}

const char* ErrorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::kVersionMismatch: return "version mismatch";
    case ErrorCode::kBadToken: return "bad token";
    case ErrorCode::kMalformed: return "malformed";
    case ErrorCode::kOutOfOrder: return "out of order";
    case ErrorCode::kTooManyClients: return "too many clients";
    case ErrorCode::kInternal: return "internal";
  }
  return "unknown";
}

}  // namespace mocap::protocol
