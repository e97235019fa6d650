// libFuzzer target: the take journal scanner on arbitrary bytes, and every group it delivered
// read again on its own from the byte range it reported (the export's backward pass), plus a
// range derived from the input that need not be one.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "server/take/journal_format.h"

namespace {

struct Ranges : mocap::take::JournalVisitor {
  void OnGroup(const mocap::Group&, const mocap::take::GroupEnd&) override { ++groups; }
  void OnGroupRecords(uint64_t begin, uint64_t end) override { ranges.emplace_back(begin, end); }
  size_t groups = 0;
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Ranges all;
  const mocap::take::JournalScan scan = mocap::take::ScanJournal(data, size, &all);
  if (scan.good_bytes > size || all.ranges.size() != all.groups) __builtin_trap();
  for (const auto& [begin, end] : all.ranges) {
    Ranges one;
    const auto again = mocap::take::ScanJournalRecords(data, size, begin, end, &one);
    // At most its one group, inside the range (a pose record inside a group, after a set
    // before it, cannot be read alone: dropped with a reason, no more).
    if (one.groups > 1 || again.good_bytes > end || (one.groups == 0 && !again.dropped))
      __builtin_trap();
  }
  if (size >= 2) {  // any range: never out of bounds
    Ranges any;
    mocap::take::ScanJournalRecords(data, size, data[0] * size / 256, data[1] * size / 128, &any);
  }
  return 0;
}
