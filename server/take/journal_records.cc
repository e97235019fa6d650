#include "server/take/journal_records.h"

#include <boost/crc.hpp>

#include "common/protocol/wire.h"

namespace mocap::take {

bool ReadRecordAt(const uint8_t* data, size_t end, size_t pos, RecordAt* record,
                  std::string* reason) {
  const size_t left = end - pos;
  if (left < 5) {
    *reason = "truncated record header (" + std::to_string(left) + " bytes)";
    return false;
  }
  const uint32_t length = ReadU32(data + pos + 1);
  const RecordType type = static_cast<RecordType>(data[pos]);
  // Built only for an error: this runs for every record of every scan.
  const auto name = [&] { return std::string(RecordTypeName(type)) + " record"; };
  if (length > kMaxRecordPayloadBytes) {
    *reason = name() + ": payload length " + std::to_string(length) + " exceeds the limit of " +
              std::to_string(kMaxRecordPayloadBytes);
    return false;
  }
  if (left - 5 < size_t{length} + 4) {
    *reason = "truncated " + name() + " (" + std::to_string(length) + "-byte payload, " +
              std::to_string(left) + " bytes left)";
    return false;
  }
  boost::crc_32_type crc;
  crc.process_bytes(data + pos, 5 + size_t{length});
  if (crc.checksum() != ReadU32(data + pos + 5 + length)) {
    *reason = name() + ": CRC mismatch (corrupted)";
    return false;
  }
  *record = RecordAt{type, data + pos + 5, length, pos + kRecordOverheadBytes + length};
  return true;
}

bool ParseViewPayload(const uint8_t* p, size_t n, size_t at, View* view, std::string* error) {
  protocol::ByteReader r(p + at, n - at);
  int32_t slot = 0;
  r.Get(&slot);
  r.Get(&view->capture_server_t_ns);
  r.Get(&view->arrival_t_ns);
  if (!r.ok()) {
    *error = "payload too short";
    return false;
  }
  if (slot < 0 || slot >= kMaxCameraSlots) {
    *error = "camera slot " + std::to_string(slot) + " out of range";
    return false;
  }
  view->camera_slot = slot;
  return GetWireFrame(p, n, at + r.position(), &view->frame, error);
}

LateViewIndex IndexLateViews(const uint8_t* data, size_t size, size_t pos) {
  LateViewIndex index;
  RecordAt record;
  std::string reason;
  while (pos < size && ReadRecordAt(data, size, pos, &record, &reason)) {
    if (record.type == RecordType::kLateView && record.length >= 8) {
      protocol::ByteReader r(record.payload, record.length);
      int64_t key = 0;
      r.Get(&key);
      index[key].push_back({pos, record.next});
    }
    pos = record.next;
  }
  return index;
}

bool ReadLateView(const uint8_t* data, size_t size, RecordRange range, int64_t* group_key,
                  View* view) {
  RecordAt record;
  std::string error;
  if (range.begin < kJournalHeaderBytes || range.begin >= range.end || range.end > size ||
      !ReadRecordAt(data, range.end, range.begin, &record, &error) || record.next != range.end ||
      record.type != RecordType::kLateView) {
    return false;
  }
  protocol::ByteReader r(record.payload, record.length);
  if (!r.Get(group_key)) return false;
  return ParseViewPayload(record.payload, record.length, r.position(), view, &error);
}

}  // namespace mocap::take
