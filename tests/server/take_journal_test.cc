// The take journal: records round trip; every truncation and every flipped bit is survived,
// with every complete record before the damage delivered and the drop reported.
#include <gtest/gtest.h>

#include <boost/crc.hpp>
#include <random>

#include "server/take/journal_format.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap::take {
namespace {

struct Built {
  std::vector<uint8_t> bytes;
  std::vector<size_t> boundaries;  // offset after the header and after each record
  std::vector<size_t> group_ends;  // offset after each GroupEnd record
};

View MakeView(int slot, uint64_t sequence, int points) {
  View v;
  v.camera_slot = slot;
  v.capture_server_t_ns = 1'000'000 * static_cast<int64_t>(sequence) + slot;
  v.arrival_t_ns = v.capture_server_t_ns + 500;
  v.frame.camera_id = static_cast<uint32_t>(slot);
  v.frame.sequence = sequence;
  v.frame.capture_t_ns = v.capture_server_t_ns - 7;
  for (int p = 0; p < points; ++p) {
    v.frame.points.push_back({p, 100.5 + p + slot, 200.25 - p, 9.5f});
  }
  return v;
}

// Three markers, A and C in the pose.
MarkerSet PosedSet() {
  MarkerSet set;
  set.names = {"A", "B", "C"};
  set.bones = {{0, 1}};
  set.pose_m = {Eigen::Vector3d(0.1, -0.2, 1.5), std::nullopt, Eigen::Vector3d(-0.3, 0.4, 0.05)};
  return set;
}

Built BuildJournal(int groups) {
  Built b;
  AppendJournalHeader(&b.bytes);
  b.boundaries.push_back(b.bytes.size());
  auto mark = [&] { b.boundaries.push_back(b.bytes.size()); };
  AppendInfo({"20261213-093012_001", SyncMode::kSequence, 8'333'333, 42}, &b.bytes), mark();
  for (int slot = 0; slot < 2; ++slot) {
    const Camera cam = testing::LookAtCamera({4.0 * slot - 2, -4, 2}, {0, 0, 1});
    EXPECT_TRUE(AppendCamera(slot, "cam" + std::to_string(slot), cam, &b.bytes));
    mark();
  }
  const size_t set_start = b.bytes.size();
  EXPECT_TRUE(AppendMarkerSet(PosedSet(), &b.bytes));
  // Two records: the MarkerSet (type u8, length u32, payload, CRC u32), then its MarkerPose.
  const uint32_t set_payload = b.bytes[set_start + 1] | b.bytes[set_start + 2] << 8 |
                               b.bytes[set_start + 3] << 16 | b.bytes[set_start + 4] << 24;
  b.boundaries.push_back(set_start + 9 + set_payload);
  mark();
  for (int g = 0; g < groups; ++g) {
    for (int slot = 0; slot < 2; ++slot) {
      EXPECT_TRUE(AppendView(MakeView(slot, g, 3), &b.bytes));
      mark();
    }
    AppendGroupEnd({static_cast<uint64_t>(g), g, 2, 8'333'333}, &b.bytes), mark();
    b.group_ends.push_back(b.bytes.size());
  }
  AppendTakeEnd({static_cast<uint64_t>(groups), 0, 8'333'333, 99}, &b.bytes), mark();
  return b;
}

struct Recorder : JournalVisitor {
  std::optional<TakeInfo> info;
  std::vector<JournalCamera> cameras;
  std::optional<MarkerSet> set;
  std::vector<Group> groups;
  std::optional<TakeEnd> end;
  void OnInfo(const TakeInfo& i) override { info = i; }
  void OnCamera(const JournalCamera& c) override { cameras.push_back(c); }
  void OnMarkerSet(const MarkerSet& s) override { set = s; }
  void OnGroup(const Group& g, const GroupEnd&) override { groups.push_back(g); }
  void OnGroupRecords(const GroupRecords& records) override {
    ranges.emplace_back(records.records.begin, records.records.end);
    late_ranges.push_back(records.late_views);
  }
  void OnTakeEnd(const TakeEnd& e) override { end = e; }
  std::vector<std::pair<uint64_t, uint64_t>> ranges;  // OnGroupRecords
  std::vector<std::vector<RecordRange>> late_ranges;
};

size_t Count(const std::vector<size_t>& offsets, size_t limit) {
  return static_cast<size_t>(std::upper_bound(offsets.begin(), offsets.end(), limit) -
                             offsets.begin());
}

TEST(TakeJournal, RoundTrip) {
  const Built b = BuildJournal(3);
  Recorder r;
  const JournalScan scan = ScanJournal(b.bytes.data(), b.bytes.size(), &r);
  EXPECT_TRUE(scan.header_ok);
  EXPECT_TRUE(scan.finished);
  EXPECT_FALSE(scan.dropped) << scan.Describe();
  EXPECT_EQ(scan.records, b.boundaries.size() - 1);
  EXPECT_EQ(scan.good_bytes, b.bytes.size());
  ASSERT_TRUE(r.info);
  EXPECT_EQ(r.info->take_name, "20261213-093012_001");
  EXPECT_EQ(r.info->sync_mode, SyncMode::kSequence);
  ASSERT_EQ(r.cameras.size(), 2u);
  EXPECT_EQ(r.cameras[1].name, "cam1");
  EXPECT_NEAR((r.cameras[1].camera_m.CenterInWorld() - Eigen::Vector3d(2, -4, 2)).norm(), 0, 1e-12);
  ASSERT_TRUE(r.set);
  EXPECT_EQ(*r.set, PosedSet());  // the pose too (its own record)
  ASSERT_EQ(r.groups.size(), 3u);
  const Group& g = r.groups[2];
  EXPECT_EQ(g.sequence, 2u);
  ASSERT_EQ(g.views.size(), 2u);
  const View expected = MakeView(1, 2, 3);
  EXPECT_EQ(g.views[1].camera_slot, 1);
  EXPECT_EQ(g.views[1].capture_server_t_ns, expected.capture_server_t_ns);
  EXPECT_EQ(g.views[1].arrival_t_ns, expected.arrival_t_ns);
  ASSERT_EQ(g.views[1].frame.points.size(), 3u);
  EXPECT_EQ(g.views[1].frame.points[2].x, expected.frame.points[2].x);
  ASSERT_TRUE(r.end);
  EXPECT_EQ(r.end->groups, 3u);
}

// Each group's records are read again on their own, out of order (the export's backward pass).
TEST(TakeJournal, GroupRecordsReadAgainOutOfOrder) {
  const Built b = BuildJournal(3);
  Recorder all;
  ScanJournal(b.bytes.data(), b.bytes.size(), &all);
  ASSERT_EQ(all.ranges.size(), 3u);
  for (size_t g = 0; g < 3; ++g) {
    EXPECT_EQ(all.ranges[g].second, b.group_ends[g]) << "group " << g;
    EXPECT_EQ(all.ranges[g].first, g == 0 ? b.boundaries[5] : b.group_ends[g - 1]) << "group " << g;
  }
  for (size_t g = 3; g-- > 0;) {
    Recorder one;
    const JournalScan scan = ScanJournalRecords(b.bytes.data(), b.bytes.size(), all.ranges[g].first,
                                                all.ranges[g].second, &one);
    EXPECT_FALSE(scan.dropped) << scan.Describe();
    ASSERT_EQ(one.groups.size(), 1u);
    EXPECT_EQ(one.groups[0].sequence, g);
    ASSERT_EQ(one.groups[0].views.size(), 2u);
    EXPECT_EQ(one.groups[0].views[1].frame.points[2].x, all.groups[g].views[1].frame.points[2].x);
    EXPECT_EQ(one.ranges, (std::vector<std::pair<uint64_t, uint64_t>>{all.ranges[g]}));
  }
  // A range that is not the journal's records, or that cuts a record: dropped, with a reason.
  Recorder none;
  const JournalScan outside =
      ScanJournalRecords(b.bytes.data(), b.bytes.size(), 4, all.ranges[0].second, &none);
  ASSERT_TRUE(outside.dropped);
  EXPECT_NE(outside.dropped->reason.find("not inside"), std::string::npos);
  const JournalScan past = ScanJournalRecords(b.bytes.data(), b.bytes.size(), all.ranges[2].first,
                                              b.bytes.size() + 1, &none);
  ASSERT_TRUE(past.dropped);
  const JournalScan cut = ScanJournalRecords(b.bytes.data(), b.bytes.size(), all.ranges[1].first,
                                             all.ranges[1].second - 1, &none);
  ASSERT_TRUE(cut.dropped);
  EXPECT_NE(cut.dropped->reason.find("truncated"), std::string::npos) << cut.dropped->reason;
  EXPECT_TRUE(none.groups.empty());
}

// Three groups of cameras 0 and 1, then late views: camera 2 for group 1 (merged), camera 0
// for group 1 (it has camera 0: not merged), camera 2 for a group not in the journal.
Built WithLateViews() {
  Built b = BuildJournal(3);
  b.bytes.resize(b.boundaries[b.boundaries.size() - 2]);  // without its TakeEnd
  b.boundaries.pop_back();
  for (const auto& [slot, key] : {std::pair{2, 1}, std::pair{0, 1}, std::pair{2, 7}}) {
    EXPECT_TRUE(AppendLateView(MakeView(slot, key, 4), key, &b.bytes));
    b.boundaries.push_back(b.bytes.size());
  }
  AppendTakeEnd({3, 0, 8'333'333, 99}, &b.bytes);
  b.boundaries.push_back(b.bytes.size());
  return b;
}

TEST(TakeJournal, LateViewsAreDeliveredInTheirGroups) {
  const Built b = WithLateViews();
  Recorder r;
  const JournalScan scan = ScanJournal(b.bytes.data(), b.bytes.size(), &r);
  EXPECT_FALSE(scan.dropped) << scan.Describe();
  EXPECT_TRUE(scan.finished);
  ASSERT_EQ(r.groups.size(), 3u);
  EXPECT_EQ(r.groups[0].views.size(), 2u);
  EXPECT_EQ(r.groups[2].views.size(), 2u);
  ASSERT_EQ(r.groups[1].views.size(), 3u);
  const View& late = r.groups[1].views[2];
  EXPECT_EQ(late.camera_slot, 2);
  EXPECT_EQ(late.frame.points.size(), 4u);
  EXPECT_EQ(late.arrival_t_ns, MakeView(2, 1, 4).arrival_t_ns);
  EXPECT_EQ(scan.late_views, 1u);
  EXPECT_EQ(scan.unmerged_late_views, 2u);
  EXPECT_NE(scan.Describe().find("1 late views in their groups"), std::string::npos);
  ASSERT_EQ(r.late_ranges.size(), 3u);
  ASSERT_EQ(r.late_ranges[1].size(), 1u);
  EXPECT_EQ(r.late_ranges[1][0].begin, b.group_ends[2]);  // the first record after group 2
  EXPECT_TRUE(r.late_ranges[0].empty());

  // Read again on its own: with its late view; a bare range of its records: without.
  Recorder one;
  ScanGroupRecords(b.bytes.data(), b.bytes.size(),
                   {{r.ranges[1].first, r.ranges[1].second}, r.late_ranges[1]}, &one);
  ASSERT_EQ(one.groups.size(), 1u);
  EXPECT_EQ(one.groups[0].views.size(), 3u);
  Recorder bare;
  ScanJournalRecords(b.bytes.data(), b.bytes.size(), r.ranges[1].first, r.ranges[1].second, &bare);
  ASSERT_EQ(bare.groups.size(), 1u);
  EXPECT_EQ(bare.groups[0].views.size(), 2u);
  // A listed range that is not a LateView of the group is left out.
  Recorder wrong;
  ScanGroupRecords(
      b.bytes.data(), b.bytes.size(),
      {{r.ranges[1].first, r.ranges[1].second}, {{r.ranges[2].first, r.ranges[2].second}}}, &wrong);
  ASSERT_EQ(wrong.groups.size(), 1u);
  EXPECT_EQ(wrong.groups[0].views.size(), 2u);
}

// A late view before its group's GroupEnd (not how the server writes them) is not merged.
TEST(TakeJournal, ALateViewBeforeItsGroupIsNotMerged) {
  Built b = BuildJournal(0);
  b.bytes.resize(b.boundaries[b.boundaries.size() - 2]);
  AppendLateView(MakeView(2, 0, 1), 0, &b.bytes);
  for (int slot = 0; slot < 2; ++slot) AppendView(MakeView(slot, 0, 3), &b.bytes);
  AppendGroupEnd({0, 0, 2, 8'333'333}, &b.bytes);
  Recorder r;
  const JournalScan scan = ScanJournal(b.bytes.data(), b.bytes.size(), &r);
  EXPECT_FALSE(scan.dropped) << scan.Describe();
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].views.size(), 2u);
  EXPECT_EQ(scan.unmerged_late_views, 1u);
}

// A journal cut inside a late view: the groups are delivered without it.
TEST(TakeJournal, ACutLateViewIsNotMerged) {
  const Built b = WithLateViews();
  const size_t late_begin = b.group_ends[2];
  const size_t late_end = b.boundaries[Count(b.boundaries, late_begin)];
  for (size_t cut : {late_end - 1, late_end - 9, late_end}) {
    Recorder r;
    const JournalScan scan = ScanJournal(b.bytes.data(), cut, &r);
    ASSERT_EQ(r.groups.size(), 3u) << "cut " << cut;
    EXPECT_EQ(r.groups[1].views.size(), cut == late_end ? 3u : 2u) << "cut " << cut;
    EXPECT_EQ(scan.dropped.has_value(), cut != late_end) << "cut " << cut;
  }
}

TEST(TakeJournal, VersionOneJournalsAreStillRead) {
  Built b = BuildJournal(2);
  b.bytes[8] = 1;
  Recorder r;
  const JournalScan scan = ScanJournal(b.bytes.data(), b.bytes.size(), &r);
  EXPECT_FALSE(scan.dropped) << scan.Describe();
  EXPECT_EQ(r.groups.size(), 2u);
}

TEST(TakeJournal, CutAtEveryByte) {
  const Built b = BuildJournal(3);
  for (size_t cut = 0; cut < b.bytes.size(); ++cut) {
    Recorder r;
    const JournalScan scan = ScanJournal(b.bytes.data(), cut, &r);
    if (cut < kJournalHeaderBytes) {
      EXPECT_FALSE(scan.header_ok);
      ASSERT_TRUE(scan.dropped);
      continue;
    }
    const size_t boundary = b.boundaries[Count(b.boundaries, cut) - 1];
    EXPECT_EQ(scan.good_bytes, boundary) << "cut " << cut;
    EXPECT_EQ(scan.records, Count(b.boundaries, cut) - 1) << "cut " << cut;
    EXPECT_EQ(r.groups.size(), Count(b.group_ends, cut)) << "cut " << cut;
    EXPECT_FALSE(scan.finished);
    EXPECT_EQ(scan.dropped.has_value(), cut != boundary) << "cut " << cut;
    if (scan.dropped) {
      EXPECT_EQ(scan.dropped->offset, boundary);
      EXPECT_EQ(scan.dropped->bytes, cut - boundary);
      EXPECT_NE(scan.dropped->reason.find("truncated"), std::string::npos) << scan.dropped->reason;
    }
  }
}

TEST(TakeJournal, FlippedBitStopsAtItsRecord) {
  const Built b = BuildJournal(2);
  std::mt19937 rng(7);
  for (size_t pos = kJournalHeaderBytes; pos < b.bytes.size(); ++pos) {
    std::vector<uint8_t> bytes = b.bytes;
    bytes[pos] ^= static_cast<uint8_t>(1u << (rng() % 8));
    Recorder r;
    const JournalScan scan = ScanJournal(bytes.data(), bytes.size(), &r);
    const size_t record_start = b.boundaries[Count(b.boundaries, pos) - 1];
    ASSERT_TRUE(scan.dropped) << "byte " << pos;
    EXPECT_EQ(scan.dropped->offset, record_start) << "byte " << pos << ": " << scan.dropped->reason;
    EXPECT_EQ(scan.good_bytes, record_start);
    EXPECT_EQ(r.groups.size(), Count(b.group_ends, record_start)) << "byte " << pos;
  }
}

TEST(TakeJournal, APoseWithoutAMarkerSetIsNamed) {
  Built b = BuildJournal(1);
  // Drop the MarkerSet record (boundaries: header, Info, 2 Cameras, MarkerSet, MarkerPose).
  b.bytes.erase(b.bytes.begin() + b.boundaries[3], b.bytes.begin() + b.boundaries[4]);
  Recorder r;
  const JournalScan scan = ScanJournal(b.bytes.data(), b.bytes.size(), &r);
  ASSERT_TRUE(scan.dropped);
  EXPECT_EQ(scan.dropped->offset, b.boundaries[3]);
  EXPECT_NE(scan.dropped->reason.find("MarkerPose"), std::string::npos) << scan.dropped->reason;
  EXPECT_FALSE(r.set);
}

// A record as the journal writes it (type u8, length u32, payload, CRC-32 of those), so that
// the payload's own checks are what stops it.
void AppendRawRecord(RecordType type, const std::vector<uint8_t>& payload,
                     std::vector<uint8_t>* out) {
  const size_t start = out->size();
  out->push_back(static_cast<uint8_t>(type));
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(payload.size() >> (8 * i)));
  out->insert(out->end(), payload.begin(), payload.end());
  boost::crc_32_type crc;
  crc.process_bytes(out->data() + start, out->size() - start);
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>(crc.checksum() >> (8 * i)));
}

TEST(TakeJournal, AMalformedPoseIsNamedAndNothingAfterItIsRead) {
  // One entry (u16 count 1) for marker 9 of a 3-marker set; then the same entry count with one
  // entry's bytes missing.
  std::vector<uint8_t> out_of_range = {1, 0, 9, 0};
  out_of_range.resize(out_of_range.size() + 24, 0);
  std::vector<uint8_t> short_entry = {1, 0, 0, 0};
  short_entry.resize(short_entry.size() + 16, 0);
  for (const auto& [payload, reason] :
       {std::pair{out_of_range, std::string("entry 0 (marker 9)")},
        std::pair{short_entry, std::string("1 entries for 3 markers in 18 bytes")}}) {
    Built b = BuildJournal(1);
    // Replace the MarkerPose record (boundaries: header, Info, 2 Cameras, MarkerSet, MarkerPose).
    std::vector<uint8_t> bytes(b.bytes.begin(), b.bytes.begin() + b.boundaries[4]);
    AppendRawRecord(RecordType::kMarkerPose, payload, &bytes);
    Recorder r;
    const JournalScan scan = ScanJournal(bytes.data(), bytes.size(), &r);
    ASSERT_TRUE(scan.dropped);
    EXPECT_EQ(scan.dropped->offset, b.boundaries[4]);
    EXPECT_NE(scan.dropped->reason.find(reason), std::string::npos) << scan.dropped->reason;
    ASSERT_TRUE(r.set);
    EXPECT_TRUE(r.set->pose_m.empty());  // the set without its bad pose
  }
}

// A LateView record whose payload is too short for its group key, or has a camera slot out of
// range: named, and nothing after it is read (the groups before it are delivered).
TEST(TakeJournal, AMalformedLateViewIsNamedAndNothingAfterItIsRead) {
  std::vector<uint8_t> bad_slot(8, 0);                   // group key 0
  for (int i = 0; i < 4; ++i) bad_slot.push_back(0xff);  // slot -1
  bad_slot.resize(bad_slot.size() + 16, 0);
  for (const auto& [payload, reason] :
       {std::pair{std::vector<uint8_t>{1, 2, 3}, std::string("payload too short")},
        std::pair{bad_slot, std::string("camera slot -1 out of range")}}) {
    Built b = BuildJournal(2);
    std::vector<uint8_t> bytes(b.bytes.begin(), b.bytes.begin() + b.group_ends[1]);
    AppendRawRecord(RecordType::kLateView, payload, &bytes);
    AppendTakeEnd({2, 0, 8'333'333, 99}, &bytes);
    Recorder r;
    const JournalScan scan = ScanJournal(bytes.data(), bytes.size(), &r);
    ASSERT_TRUE(scan.dropped);
    EXPECT_EQ(scan.dropped->offset, b.group_ends[1]);
    EXPECT_NE(scan.dropped->reason.find("bad LateView record: " + reason), std::string::npos)
        << scan.dropped->reason;
    EXPECT_EQ(r.groups.size(), 2u);
    EXPECT_FALSE(scan.finished);
  }
}

TEST(TakeJournal, NotAJournal) {
  const std::string text = "PathFileType\t4\t(X/Y/Z)\ttake.trc\n";
  const JournalScan scan =
      ScanJournal(reinterpret_cast<const uint8_t*>(text.data()), text.size(), nullptr);
  EXPECT_FALSE(scan.header_ok);
  ASSERT_TRUE(scan.dropped);
  EXPECT_NE(scan.dropped->reason.find("not a take journal"), std::string::npos);
  EXPECT_FALSE(ScanJournal(nullptr, 0, nullptr).header_ok);
}

TEST(TakeJournal, WrongVersionIsNamed) {
  Built b = BuildJournal(1);
  b.bytes[8] = 9;
  const JournalScan scan = ScanJournal(b.bytes.data(), b.bytes.size(), nullptr);
  ASSERT_TRUE(scan.dropped);
  EXPECT_NE(scan.dropped->reason.find("version 9"), std::string::npos) << scan.dropped->reason;
}

TEST(TakeJournal, OversizedLengthIsRejectedBeforeReading) {
  Built b = BuildJournal(1);
  const size_t at = b.boundaries[0];
  b.bytes[at + 1] = 0xff, b.bytes[at + 2] = 0xff, b.bytes[at + 3] = 0xff, b.bytes[at + 4] = 0x7f;
  const JournalScan scan = ScanJournal(b.bytes.data(), b.bytes.size(), nullptr);
  ASSERT_TRUE(scan.dropped);
  EXPECT_NE(scan.dropped->reason.find("exceeds the limit"), std::string::npos);
  EXPECT_EQ(scan.records, 0u);
}

TEST(TakeJournal, ViewsWithoutGroupEndAreReportedNotDelivered) {
  const Built b = BuildJournal(2);
  // Up to and including the first view of group 1 (after group 0's GroupEnd).
  const size_t cut = b.boundaries[Count(b.boundaries, b.group_ends[0])];
  Recorder r;
  const JournalScan scan = ScanJournal(b.bytes.data(), cut, &r);
  EXPECT_FALSE(scan.dropped);
  EXPECT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(scan.incomplete_views, 1u);
  EXPECT_NE(scan.Describe().find("incomplete group"), std::string::npos);
}

}  // namespace
}  // namespace mocap::take
