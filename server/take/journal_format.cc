#include "server/take/journal_format.h"

#include <boost/crc.hpp>
#include <sstream>

#include "common/protocol/codec.h"
#include "common/protocol/wire.h"

namespace mocap::take {
namespace {

using protocol::ByteWriter;

uint32_t Crc32(const uint8_t* data, size_t size) {
  boost::crc_32_type crc;
  crc.process_bytes(data, size);
  return crc.checksum();
}

// Appends type and a length placeholder; returns the record's start offset.
size_t BeginRecord(RecordType type, std::vector<uint8_t>* out) {
  const size_t start = out->size();
  ByteWriter w(out);
  w.Put(static_cast<uint8_t>(type));
  w.Put(uint32_t{0});
  return start;
}

void EndRecord(size_t start, std::vector<uint8_t>* out) {
  const size_t payload = out->size() - start - 5;
  ByteWriter w(out);
  w.PatchU32(start + 1, static_cast<uint32_t>(payload));
  w.Put(Crc32(out->data() + start, out->size() - start));
}

// Appends the wire frame of `message` to the open record; on failure rolls the record back.
bool PutWireFrame(const protocol::Message& message, size_t start, std::vector<uint8_t>* out) {
  if (protocol::EncodeTo(message, out)) return true;
  out->resize(start);
  return false;
}

}  // namespace

const char* RecordTypeName(RecordType type) {
  switch (type) {
    case RecordType::kInfo:
      return "Info";
    case RecordType::kCamera:
      return "Camera";
    case RecordType::kMarkerSet:
      return "MarkerSet";
    case RecordType::kView:
      return "View";
    case RecordType::kGroupEnd:
      return "GroupEnd";
    case RecordType::kTakeEnd:
      return "TakeEnd";
    case RecordType::kMarkerPose:
      return "MarkerPose";
    case RecordType::kLateView:
      return "LateView";
  }
  return "unknown";
}

void AppendJournalHeader(std::vector<uint8_t>* out) {
  out->insert(out->end(), kJournalMagic, kJournalMagic + 8);
  ByteWriter w(out);
  w.Put(kJournalVersion);
  w.Put(uint32_t{0});
}

void AppendInfo(const TakeInfo& info, std::vector<uint8_t>* out) {
  const size_t start = BeginRecord(RecordType::kInfo, out);
  ByteWriter w(out);
  w.PutString(info.take_name.substr(0, kMaxTakeNameBytes));
  w.Put(static_cast<uint8_t>(info.sync_mode == SyncMode::kSequence ? 1 : 0));
  w.Put(info.configured_period_ns);
  w.Put(info.start_unix_ns);
  EndRecord(start, out);
}

bool AppendCamera(int slot, const std::string& name, const Camera& camera_m,
                  std::vector<uint8_t>* out) {
  if (slot < 0 || slot >= kMaxCameraSlots || name.size() > protocol::kMaxNameBytes) return false;
  const size_t start = BeginRecord(RecordType::kCamera, out);
  ByteWriter w(out);
  w.Put(static_cast<int32_t>(slot));
  w.PutString(name);
  if (!PutWireFrame(protocol::Calibration{camera_m}, start, out)) return false;
  EndRecord(start, out);
  return true;
}

bool AppendMarkerSet(const MarkerSet& set, std::vector<uint8_t>* out) {
  const size_t start = BeginRecord(RecordType::kMarkerSet, out);
  if (!PutWireFrame(protocol::MarkerSetMessage{set}, start, out)) return false;
  EndRecord(start, out);
  if (set.pose_m.empty()) return true;
  const size_t pose_start = BeginRecord(RecordType::kMarkerPose, out);
  ByteWriter w(out);
  w.Put(static_cast<uint16_t>(set.PosedCount()));
  for (size_t m = 0; m < set.pose_m.size(); ++m) {
    if (!set.pose_m[m]) continue;
    w.Put(static_cast<uint16_t>(m));
    for (int i = 0; i < 3; ++i) w.Put((*set.pose_m[m])[i]);
  }
  EndRecord(pose_start, out);
  return true;
}

namespace {

bool AppendViewRecord(RecordType type, const View& view, const int64_t* group_key,
                      std::vector<uint8_t>* out) {
  if (view.camera_slot < 0 || view.camera_slot >= kMaxCameraSlots) return false;
  const size_t start = BeginRecord(type, out);
  ByteWriter w(out);
  if (group_key) w.Put(*group_key);
  w.Put(static_cast<int32_t>(view.camera_slot));
  w.Put(view.capture_server_t_ns);
  w.Put(view.arrival_t_ns);
  if (!PutWireFrame(view.frame, start, out)) return false;
  EndRecord(start, out);
  return true;
}

}  // namespace

bool AppendView(const View& view, std::vector<uint8_t>* out) {
  return AppendViewRecord(RecordType::kView, view, nullptr, out);
}

bool AppendLateView(const View& view, int64_t group_key, std::vector<uint8_t>* out) {
  return AppendViewRecord(RecordType::kLateView, view, &group_key, out);
}

void AppendGroupEnd(const GroupEnd& end, std::vector<uint8_t>* out) {
  const size_t start = BeginRecord(RecordType::kGroupEnd, out);
  ByteWriter w(out);
  w.Put(end.sequence);
  w.Put(end.key);
  w.Put(end.views);
  w.Put(end.frame_period_ns);
  EndRecord(start, out);
}

void AppendTakeEnd(const TakeEnd& end, std::vector<uint8_t>* out) {
  const size_t start = BeginRecord(RecordType::kTakeEnd, out);
  ByteWriter w(out);
  w.Put(end.groups);
  w.Put(end.dropped_groups);
  w.Put(end.frame_period_ns);
  w.Put(end.stop_unix_ns);
  EndRecord(start, out);
}

std::string JournalScan::Describe() const {
  std::ostringstream oss;
  oss << records << " good records, " << groups << " complete frame groups"
      << (finished ? ", finished" : ", unfinished (no TakeEnd record)");
  if (late_views > 0) oss << ", " << late_views << " late views in their groups";
  if (unmerged_late_views > 0) {
    oss << ", " << unmerged_late_views << " late views in no group ignored";
  }
  if (incomplete_views > 0)
    oss << ", " << incomplete_views << " views of an incomplete group ignored";
  if (dropped) {
    oss << "; dropped " << dropped->bytes << " bytes at offset " << dropped->offset << ": "
        << dropped->reason;
  }
  return oss.str();
}

}  // namespace mocap::take
