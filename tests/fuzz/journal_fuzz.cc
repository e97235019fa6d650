// libFuzzer target: the take journal scanner on arbitrary bytes, and every group it delivered
// read again on its own from the records it reported, late views included (the export's
// backward pass), plus a range derived from the input that need not be one.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "server/take/journal_format.h"

namespace {

struct Ranges : mocap::take::JournalVisitor {
  void OnGroup(const mocap::Group& g, const mocap::take::GroupEnd&) override {
    views.push_back(g.views.size());
  }
  void OnGroupRecords(const mocap::take::GroupRecords& r) override { ranges.push_back(r); }
  std::vector<size_t> views;  // per group delivered
  std::vector<mocap::take::GroupRecords> ranges;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Ranges all;
  const mocap::take::JournalScan scan = mocap::take::ScanJournal(data, size, &all);
  if (scan.good_bytes > size || all.ranges.size() != all.views.size()) __builtin_trap();
  for (size_t g = 0; g < all.ranges.size(); ++g) {
    Ranges one;
    const auto& range = all.ranges[g];
    const auto again = mocap::take::ScanGroupRecords(data, size, range, &one);
    // At most its one group, inside the range (a pose record inside a group, after a set
    // before it, cannot be read alone: dropped with a reason, no more), with the same views
    // (its late ones too).
    const size_t groups = one.views.size();
    if (groups > 1 || again.good_bytes > range.records.end || (groups == 0 && !again.dropped))
      __builtin_trap();
    if (groups == 1 && one.views[0] != all.views[g]) __builtin_trap();
  }
  if (size >= 2) {  // any range: never out of bounds
    Ranges any;
    mocap::take::ScanJournalRecords(data, size, data[0] * size / 256, data[1] * size / 128, &any);
  }
  return 0;
}
