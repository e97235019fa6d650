// Record-level reading of take journals, shared by the scanner (journal_scan.cc): one record's
// framing (length limit, bytes present, CRC), a View payload, and the index of LateView records.
// Pure functions over bytes; never throw; every length is checked against the bytes present
// before anything is read. Internal to server/take.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/protocol/codec.h"
#include "server/take/journal_format.h"

namespace mocap::take {

// A little-endian u32 at p.
inline uint32_t ReadU32(const uint8_t* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}

struct RecordAt {
  RecordType type = RecordType::kInfo;  // as read: may be a value with no name
  const uint8_t* payload = nullptr;
  uint32_t length = 0;
  size_t next = 0;  // where the next record starts
};

// The record starting at data[pos] and ending at or before `end`: false with a reason (naming
// the record type) when it is truncated, too long or its CRC does not match.
bool ReadRecordAt(const uint8_t* data, size_t end, size_t pos, RecordAt* record,
                  std::string* reason);

// Decodes exactly one wire frame filling data[at, size) as a T.
template <typename T>
bool GetWireFrame(const uint8_t* data, size_t size, size_t at, T* value, std::string* error) {
  const protocol::DecodeResult d = protocol::Decode(data + at, size - at);
  if (d.status != protocol::DecodeStatus::kComplete) {
    *error = d.status == protocol::DecodeStatus::kBad ? "embedded wire frame: " + d.error
                                                      : "embedded wire frame is truncated";
    return false;
  }
  if (d.bytes_consumed != size - at) {
    *error = "bytes left over after the embedded wire frame";
    return false;
  }
  const T* typed = std::get_if<T>(&d.message);
  if (typed == nullptr) {
    *error = "embedded wire frame has the wrong message type";
    return false;
  }
  *value = *typed;
  return true;
}

// A View payload p[at, n) (slot, times, wire Frame2D); false with a reason when malformed.
bool ParseViewPayload(const uint8_t* p, size_t n, size_t at, View* view, std::string* error);

// LateView records by the key of the group they belong to, in file order.
using LateViewIndex = std::map<int64_t, std::vector<RecordRange>>;
// The LateView records among the good records from data[pos] on (stops where a scan would: at
// the first truncated, too long or corrupted record). Only their framing and key are checked.
LateViewIndex IndexLateViews(const uint8_t* data, size_t size, size_t pos);
// The LateView record data[range): false when it is not one good, well-formed LateView record.
bool ReadLateView(const uint8_t* data, size_t size, RecordRange range, int64_t* group_key,
                  View* view);

}  // namespace mocap::take
