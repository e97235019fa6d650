// libFuzzer target: the take journal scanner on arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "server/take/journal_format.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  mocap::take::JournalVisitor visitor;
  const mocap::take::JournalScan scan = mocap::take::ScanJournal(data, size, &visitor);
  if (scan.good_bytes > size) __builtin_trap();
  return 0;
}
