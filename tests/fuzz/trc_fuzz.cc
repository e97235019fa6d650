// libFuzzer target: the TRC reader on arbitrary text.
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "common/formats/trc_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  (void)mocap::ReadTrc(in, "fuzz.trc");
  return 0;
}
