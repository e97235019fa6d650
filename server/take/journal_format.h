// The take journal: an append-only log of everything needed to re-triangulate a take, written
// while it is captured (docs/takes.md has the byte layout).
//
// File: a 16-byte header (magic "MOCAPJNL", u32 version, u32 flags = 0), then records
//   type u8 | payload length u32 | payload | CRC-32 u32 of (type, length, payload)
// all little-endian (boost::crc_32_type, the zip/PNG CRC). Payloads reuse the wire codec
// (protocol/codec.h): a Calibration, MarkerSet or Frame2D record embeds the complete wire frame.
// Record order: Info, then Camera / MarkerSet records whenever they change, View records of one
// frame group followed by its GroupEnd, ..., and TakeEnd when the take was stopped cleanly.
// A LateView record (version 2) is a view that arrived after its group was released: written
// when it arrives, after that group's GroupEnd, and given to the readers inside its group (the
// scanner indexes them first), so a camera that falls behind loses nothing from the recording.
// A take without TakeEnd is unfinished (the server died): it is read up to its last good record.
//
// Units: cameras in metres (world frame, Z up); times in ns (server steady clock for the views
// and groups, Unix time for the wall-clock stamps). Threading: pure functions, reentrant.
// Failure: the scanner never throws on data; it stops at the first bad or truncated record and
// says where and why (JournalScan::dropped). Every length and count is checked against the
// limits below and the bytes present before anything is allocated.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"
#include "server/frame_synchronizer.h"

namespace mocap::take {

constexpr char kJournalMagic[8] = {'M', 'O', 'C', 'A', 'P', 'J', 'N', 'L'};
constexpr uint32_t kJournalVersion = 2;        // written
constexpr uint32_t kOldestJournalVersion = 1;  // read too (it has no LateView records)
constexpr size_t kJournalHeaderBytes = 16;
constexpr size_t kRecordOverheadBytes = 9;             // type, length, CRC
constexpr uint32_t kMaxRecordPayloadBytes = 2u << 20;  // 2 MiB (a wire frame is at most 1 MiB)
constexpr uint32_t kMaxViewsPerGroup = 1024;
constexpr int kMaxCameraSlots = 1024;
constexpr uint32_t kMaxTakeNameBytes = 256;

enum class RecordType : uint8_t {
  kInfo = 1,       // TakeInfo
  kCamera = 2,     // i32 slot, string name, wire Calibration frame (camera in metres)
  kMarkerSet = 3,  // wire MarkerSet frame
  kView = 4,       // i32 slot, i64 capture_server_t_ns, i64 arrival_t_ns, wire Frame2D frame
  kGroupEnd = 5,   // GroupEnd: the View records since the previous GroupEnd form one group
  kTakeEnd = 6,    // TakeEnd
  // The pose of the MarkerSet record just before it (MarkerSet::pose_m, not on the wire):
  // u16 count, count x (u16 marker index, f64 x, y, z metres).
  kMarkerPose = 7,
  // A view released late (version 2): i64 key of the group it belongs to, then as View.
  kLateView = 8,
};
const char* RecordTypeName(RecordType type);

struct TakeInfo {
  std::string take_name;  // the take folder's name, e.g. 20261213-093012_001
  SyncMode sync_mode = SyncMode::kTime;
  int64_t configured_period_ns = 0;  // --rate given to the server; 0: estimated
  int64_t start_unix_ns = 0;
};

struct JournalCamera {
  int slot = 0;
  std::string name;
  Camera camera_m;
  uint64_t first_group = 0;  // filled by the scanner: groups completed before this record
};

struct GroupEnd {
  uint64_t sequence = 0;
  int64_t key = 0;              // as Group::key (sequence or first view's time)
  uint32_t views = 0;           // View records that belong to this group
  int64_t frame_period_ns = 0;  // the server's estimate when the group was released (0: none)
};

struct TakeEnd {
  uint64_t groups = 0;          // groups journalled
  uint64_t dropped_groups = 0;  // groups lost because the journal's queue was full
  int64_t frame_period_ns = 0;
  int64_t stop_unix_ns = 0;
};

// ---- Writing: each function appends one complete record (with its CRC) to `out`. ----
void AppendJournalHeader(std::vector<uint8_t>* out);
void AppendInfo(const TakeInfo& info, std::vector<uint8_t>* out);
// False (nothing appended) when the camera or name breaks a wire-codec limit.
bool AppendCamera(int slot, const std::string& name, const Camera& camera_m,
                  std::vector<uint8_t>* out);
bool AppendMarkerSet(const MarkerSet& set, std::vector<uint8_t>* out);
bool AppendView(const View& view, std::vector<uint8_t>* out);
bool AppendLateView(const View& view, int64_t group_key, std::vector<uint8_t>* out);
void AppendGroupEnd(const GroupEnd& end, std::vector<uint8_t>* out);
void AppendTakeEnd(const TakeEnd& end, std::vector<uint8_t>* out);

// ---- Reading ----
// A byte range [begin, end) of the journal's records.
struct RecordRange {
  uint64_t begin = 0;
  uint64_t end = 0;
};
// Where a group's records are: its View records and GroupEnd, and the LateView records that
// were merged into it (each one record, later in the file).
struct GroupRecords {
  RecordRange records;
  std::vector<RecordRange> late_views;
};

class JournalVisitor {
 public:
  virtual ~JournalVisitor() = default;
  virtual void OnInfo(const TakeInfo&) {}
  virtual void OnCamera(const JournalCamera&) {}
  virtual void OnMarkerSet(const MarkerSet&) {}
  // A complete group: its views (slots, server times, 2D points; its late views last, in the
  // order they arrived) and its GroupEnd record (whose `views` counts the View records only).
  virtual void OnGroup(const Group&, const GroupEnd&) {}
  // Right after OnGroup: where the group's records are, which ScanGroupRecords reads again.
  virtual void OnGroupRecords(const GroupRecords&) {}
  virtual void OnTakeEnd(const TakeEnd&) {}
  // Called about every kProgressBytes of good records, with the offset reached.
  virtual void OnProgress(uint64_t) {}
};
constexpr uint64_t kProgressBytes = 1u << 20;

struct JournalDrop {
  uint64_t offset = 0;  // byte offset in the file where reading stopped
  uint64_t bytes = 0;   // bytes from there to the end of the data, all ignored
  std::string reason;
};

struct JournalScan {
  bool header_ok = false;
  uint64_t records = 0;           // good records
  uint64_t groups = 0;            // complete groups delivered
  uint64_t good_bytes = 0;        // the file up to the end of the last good record
  uint64_t incomplete_views = 0;  // View records after the last GroupEnd (not delivered)
  uint64_t late_views = 0;        // LateView records merged into the groups delivered
  // LateView records read but in no group: their group is not in the journal (released before
  // the take started, or dropped), or already has a view of that camera, or is full.
  uint64_t unmerged_late_views = 0;
  bool finished = false;  // a TakeEnd record was read
  std::optional<JournalDrop> dropped;
  std::string Describe() const;  // one line: records, groups, what was dropped
};

// Scans data[0, size): checks the header, then delivers every good record to `visitor` in order,
// stopping at the first truncated or corrupted one. Each group is delivered with the LateView
// records of its key found after its GroupEnd (among the good records: a first pass over the
// data indexes them, checking lengths and CRCs as the scan does). Pure: no I/O.
JournalScan ScanJournal(const uint8_t* data, size_t size, JournalVisitor* visitor);
// Reads the records in data[begin, end) as ScanJournal does (no header: begin must be where a
// record starts) without merging any late view. A range outside the data, or one that does not
// end on a record's end, is dropped with a reason.
JournalScan ScanJournalRecords(const uint8_t* data, size_t size, uint64_t begin, uint64_t end,
                               JournalVisitor* visitor);
// One group read again, out of order, from what OnGroupRecords gave: its records, with the late
// views listed merged into it (a listed range that is not a good LateView record of the group's
// key is left out).
JournalScan ScanGroupRecords(const uint8_t* data, size_t size, const GroupRecords& group,
                             JournalVisitor* visitor);

}  // namespace mocap::take
