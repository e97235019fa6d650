// Payload layouts of each message type (internal to the codec; docs/protocol.md documents them).
// Encode* append to a ByteWriter and return false with a reason when a limit is broken;
// Decode* read from a ByteReader positioned at the payload and return false with a reason.
#pragma once

#include <string>

#include "common/protocol/messages.h"
#include "common/protocol/wire.h"

namespace mocap::protocol::payloads {

bool Encode(const Hello& m, ByteWriter& w, std::string* error);
bool Encode(const Calibration& m, ByteWriter& w, std::string* error);
bool Encode(const MarkerSetMessage& m, ByteWriter& w, std::string* error);
bool Encode(const Frame2D& m, ByteWriter& w, std::string* error);
bool Encode(const EndOfStream& m, ByteWriter& w, std::string* error);
bool Encode(const TimeSyncRequest& m, ByteWriter& w, std::string* error);
bool Encode(const TimeSyncReply& m, ByteWriter& w, std::string* error);
bool Encode(const StatusMessage& m, ByteWriter& w, std::string* error);
bool Encode(const ErrorMessage& m, ByteWriter& w, std::string* error);
bool Encode(const Control& m, ByteWriter& w, std::string* error);

bool Decode(ByteReader& r, Hello* m, std::string* error);
bool Decode(ByteReader& r, Calibration* m, std::string* error);
bool Decode(ByteReader& r, MarkerSetMessage* m, std::string* error);
bool Decode(ByteReader& r, Frame2D* m, std::string* error);
bool Decode(ByteReader& r, EndOfStream* m, std::string* error);
bool Decode(ByteReader& r, TimeSyncRequest* m, std::string* error);
bool Decode(ByteReader& r, TimeSyncReply* m, std::string* error);
bool Decode(ByteReader& r, StatusMessage* m, std::string* error);
bool Decode(ByteReader& r, ErrorMessage* m, std::string* error);
bool Decode(ByteReader& r, Control* m, std::string* error);

}  // namespace mocap::protocol::payloads
