// ScanJournal (journal_format.h): the pure parser of take journals.
#include <algorithm>
#include <cstring>
#include <set>
#include <sstream>

#include "common/protocol/codec.h"
#include "common/protocol/wire.h"
#include "server/take/journal_format.h"
#include "server/take/journal_records.h"

namespace mocap::take {
namespace {

using protocol::ByteReader;

class Scanner {
 public:
  // `late` (may be null: no late view is merged) indexes LateView records of data[0, size).
  Scanner(JournalVisitor* visitor, JournalScan* scan, const uint8_t* data, size_t size,
          const LateViewIndex* late)
      : visitor_(visitor), scan_(scan), data_(data), size_(size), late_(late) {}

  // Parses one record payload and applies it; false with a reason when it is malformed.
  // The record is data[begin, end) of the journal.
  bool Apply(RecordType type, const uint8_t* p, size_t n, uint64_t begin, uint64_t end,
             std::string* error) {
    ByteReader r(p, n);
    if (pending_.views.empty() && (type == RecordType::kView || type == RecordType::kGroupEnd))
      group_begin_ = begin;
    record_end_ = end;
    switch (type) {
      case RecordType::kInfo:
        return ApplyInfo(r, error);
      case RecordType::kCamera:
        return ApplyCamera(r, p, n, error);
      case RecordType::kMarkerSet: {
        protocol::MarkerSetMessage m;
        if (!GetWireFrame(p, n, 0, &m, error)) return false;
        marker_set_ = m.marker_set;
        if (visitor_) visitor_->OnMarkerSet(m.marker_set);
        return true;
      }
      case RecordType::kMarkerPose:
        return ApplyMarkerPose(r, error);
      case RecordType::kView:
        return ApplyView(r, p, n, error);
      case RecordType::kGroupEnd:
        return ApplyGroupEnd(r, error);
      case RecordType::kTakeEnd:
        return ApplyTakeEnd(r, error);
      case RecordType::kLateView:
        return ApplyLateView(r, p, n, begin, error);
    }
    *error = "unknown record type " + std::to_string(static_cast<int>(type));
    return false;
  }
  size_t pending_views() const { return pending_.views.size(); }

 private:
  bool Exact(ByteReader& r, std::string* error) {
    if (!r.ok())
      *error = "payload too short";
    else if (r.remaining() != 0)
      *error = std::to_string(r.remaining()) + " bytes left over";
    return r.ok() && r.remaining() == 0;
  }
  bool ApplyInfo(ByteReader& r, std::string* error) {
    TakeInfo info;
    uint8_t mode = 0;
    r.GetString(&info.take_name, kMaxTakeNameBytes);
    r.Get(&mode);
    r.Get(&info.configured_period_ns);
    r.Get(&info.start_unix_ns);
    if (!Exact(r, error)) return false;
    if (mode > 1 || info.configured_period_ns < 0) {
      *error = "bad sync mode or frame period";
      return false;
    }
    info.sync_mode = mode == 1 ? SyncMode::kSequence : SyncMode::kTime;
    if (visitor_) visitor_->OnInfo(info);
    return true;
  }
  bool ApplyCamera(ByteReader& r, const uint8_t* p, size_t n, std::string* error) {
    JournalCamera camera;
    int32_t slot = 0;
    r.Get(&slot);
    r.GetString(&camera.name, protocol::kMaxNameBytes);
    if (!r.ok()) return Exact(r, error);
    if (slot < 0 || slot >= kMaxCameraSlots) {
      *error = "camera slot " + std::to_string(slot) + " out of range";
      return false;
    }
    protocol::Calibration calibration;
    if (!GetWireFrame(p, n, r.position(), &calibration, error)) return false;
    camera.slot = slot;
    camera.camera_m = calibration.camera;
    camera.first_group = scan_->groups;
    if (visitor_) visitor_->OnCamera(camera);
    return true;
  }
  // The pose belongs to the MarkerSet record before it: the set is given again, with its pose.
  bool ApplyMarkerPose(ByteReader& r, std::string* error) {
    if (!marker_set_) {
      *error = "MarkerPose record without a MarkerSet record before it";
      return false;
    }
    uint16_t count = 0;
    r.Get(&count);
    constexpr size_t kEntryBytes = 2 + 3 * 8;
    if (!r.ok() || count > marker_set_->names.size() ||
        size_t{count} * kEntryBytes != r.remaining()) {
      *error = "MarkerPose: " + std::to_string(count) + " entries for " +
               std::to_string(marker_set_->size()) + " markers in " +
               std::to_string(r.remaining()) + " bytes";
      return false;
    }
    MarkerSet set = *marker_set_;
    set.pose_m.assign(set.names.size(), std::nullopt);
    for (int i = 0; i < count; ++i) {
      uint16_t m = 0;
      Eigen::Vector3d at;
      r.Get(&m);
      r.Get(&at.x());
      r.Get(&at.y());
      r.Get(&at.z());
      if (m >= set.names.size() || set.pose_m[m] || !at.allFinite()) {
        *error = "MarkerPose: entry " + std::to_string(i) + " (marker " + std::to_string(m) +
                 ") is out of range, repeated or not finite";
        return false;
      }
      set.pose_m[m] = at;
    }
    if (!Exact(r, error)) return false;
    if (visitor_) visitor_->OnMarkerSet(set);
    return true;
  }
  bool ApplyView(ByteReader&, const uint8_t* p, size_t n, std::string* error) {
    if (pending_.views.size() >= kMaxViewsPerGroup) {
      *error = "more than " + std::to_string(kMaxViewsPerGroup) + " views in one group";
      return false;
    }
    View view;
    if (!ParseViewPayload(p, n, 0, &view, error)) return false;
    pending_.views.push_back(std::move(view));
    return true;
  }
  // Checked like a View; merged (or not) when its group ended, before it in the file.
  bool ApplyLateView(ByteReader& r, const uint8_t* p, size_t n, uint64_t begin,
                     std::string* error) {
    int64_t key = 0;
    View view;
    if (!r.Get(&key)) {
      *error = "payload too short";
      return false;
    }
    if (!ParseViewPayload(p, n, r.position(), &view, error)) return false;
    if (merged_.count(begin) == 0) ++scan_->unmerged_late_views;
    return true;
  }
  // The late views of the group that ends at record_end_ with `key`, after it in the file.
  void MergeLateViews(int64_t key, GroupRecords* records) {
    if (late_ == nullptr) return;
    const auto found = late_->find(key);
    if (found == late_->end()) return;
    for (const RecordRange& range : found->second) {
      if (range.begin < record_end_ || merged_.count(range.begin) != 0) continue;
      if (pending_.views.size() >= kMaxViewsPerGroup) return;
      int64_t late_key = 0;
      View view;
      if (!ReadLateView(data_, size_, range, &late_key, &view) || late_key != key) continue;
      const bool camera_there =
          std::any_of(pending_.views.begin(), pending_.views.end(),
                      [&](const View& v) { return v.camera_slot == view.camera_slot; });
      if (camera_there) continue;
      pending_.views.push_back(std::move(view));
      records->late_views.push_back(range);
      merged_.insert(range.begin);
      ++scan_->late_views;
    }
  }
  bool ApplyGroupEnd(ByteReader& r, std::string* error) {
    GroupEnd end;
    r.Get(&end.sequence);
    r.Get(&end.key);
    r.Get(&end.views);
    r.Get(&end.frame_period_ns);
    if (!Exact(r, error)) return false;
    if (end.views != pending_.views.size()) {
      *error = "GroupEnd counts " + std::to_string(end.views) + " views, the journal holds " +
               std::to_string(pending_.views.size());
      return false;
    }
    pending_.key = end.key;
    pending_.sequence = end.sequence;
    GroupRecords records{{group_begin_, record_end_}, {}};
    MergeLateViews(end.key, &records);
    ++scan_->groups;
    if (visitor_) {
      visitor_->OnGroup(pending_, end);
      visitor_->OnGroupRecords(records);
    }
    pending_.views.clear();
    return true;
  }
  bool ApplyTakeEnd(ByteReader& r, std::string* error) {
    TakeEnd end;
    r.Get(&end.groups);
    r.Get(&end.dropped_groups);
    r.Get(&end.frame_period_ns);
    r.Get(&end.stop_unix_ns);
    if (!Exact(r, error)) return false;
    scan_->finished = true;
    if (visitor_) visitor_->OnTakeEnd(end);
    return true;
  }

  JournalVisitor* visitor_;
  std::optional<MarkerSet> marker_set_;  // of the last MarkerSet record
  JournalScan* scan_;
  const uint8_t* data_;
  size_t size_;
  const LateViewIndex* late_;
  std::set<uint64_t> merged_;  // where the late views merged so far start
  Group pending_;
  uint64_t group_begin_ = 0;  // where the pending group's first record starts
  uint64_t record_end_ = 0;   // of the record being applied
};

void Drop(JournalScan* scan, size_t offset, size_t size, const std::string& reason) {
  scan->dropped = JournalDrop{offset, size - offset, reason};
}

bool CheckHeader(const uint8_t* data, size_t size, JournalScan* scan) {
  if (size < kJournalHeaderBytes) {
    Drop(scan, 0, size,
         "shorter than the " + std::to_string(kJournalHeaderBytes) + "-byte journal header");
    return false;
  }
  if (std::memcmp(data, kJournalMagic, 8) != 0) {
    Drop(scan, 0, size, "not a take journal (the file does not start with MOCAPJNL)");
    return false;
  }
  const uint32_t version = ReadU32(data + 8);
  if (version < kOldestJournalVersion || version > kJournalVersion) {
    Drop(scan, 0, size,
         "journal version " + std::to_string(version) + ", this build reads " +
             std::to_string(kOldestJournalVersion) + " to " + std::to_string(kJournalVersion));
    return false;
  }
  scan->header_ok = true;
  scan->good_bytes = kJournalHeaderBytes;
  return true;
}

// Applies the records of data[pos, end) in order, up to the first bad one.
void ScanRecords(const uint8_t* data, size_t end, size_t pos, JournalVisitor* visitor,
                 Scanner* scanner, JournalScan* scan) {
  while (pos < end) {
    RecordAt record;
    std::string reason;
    if (!ReadRecordAt(data, end, pos, &record, &reason)) {
      Drop(scan, pos, end, reason);
      break;
    }
    std::string error;
    if (!scanner->Apply(record.type, record.payload, record.length, pos, record.next, &error)) {
      Drop(scan, pos, end, "bad " + std::string(RecordTypeName(record.type)) + " record: " + error);
      break;
    }
    ++scan->records;
    if (visitor && record.next / kProgressBytes != scan->good_bytes / kProgressBytes) {
      visitor->OnProgress(record.next);
    }
    pos = record.next;
    scan->good_bytes = pos;
  }
  scan->incomplete_views = scanner->pending_views();
}

// Checks data[begin, end) is a range of the journal's records; drops it with a reason if not.
bool CheckRange(size_t size, uint64_t begin, uint64_t end, JournalScan* scan) {
  if (begin < kJournalHeaderBytes || begin > end || end > size) {
    Drop(scan, std::min<uint64_t>(begin, size), size,
         "record range [" + std::to_string(begin) + ", " + std::to_string(end) +
             ") is not inside the journal's records (" + std::to_string(size) + " bytes)");
    return false;
  }
  scan->header_ok = true;
  scan->good_bytes = begin;
  return true;
}

}  // namespace

JournalScan ScanJournal(const uint8_t* data, size_t size, JournalVisitor* visitor) {
  JournalScan scan;
  if (!CheckHeader(data, size, &scan)) return scan;
  const LateViewIndex late = IndexLateViews(data, size, kJournalHeaderBytes);
  Scanner scanner(visitor, &scan, data, size, &late);
  ScanRecords(data, size, kJournalHeaderBytes, visitor, &scanner, &scan);
  return scan;
}

JournalScan ScanJournalRecords(const uint8_t* data, size_t size, uint64_t begin, uint64_t end,
                               JournalVisitor* visitor) {
  JournalScan scan;
  if (!CheckRange(size, begin, end, &scan)) return scan;
  Scanner scanner(visitor, &scan, data, size, nullptr);
  ScanRecords(data, end, begin, visitor, &scanner, &scan);
  return scan;
}

JournalScan ScanGroupRecords(const uint8_t* data, size_t size, const GroupRecords& group,
                             JournalVisitor* visitor) {
  JournalScan scan;
  if (!CheckRange(size, group.records.begin, group.records.end, &scan)) return scan;
  LateViewIndex late;
  for (const RecordRange& range : group.late_views) {
    int64_t key = 0;
    View view;
    if (ReadLateView(data, size, range, &key, &view)) late[key].push_back(range);
  }
  Scanner scanner(visitor, &scan, data, size, &late);
  ScanRecords(data, group.records.end, group.records.begin, visitor, &scanner, &scan);
  return scan;
}

}  // namespace mocap::take
