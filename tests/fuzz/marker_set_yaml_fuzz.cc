// libFuzzer target: the marker set YAML reader (common/util/yaml_guard.h, then OpenCV FileStorage)
// on arbitrary text. A set it accepts must be valid (ValidateMarkerSet), else it aborts.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "common/markers/marker_set.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto set = mocap::ReadMarkerSetFromString(
      std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  if (set.ok() && !mocap::ValidateMarkerSet(*set, "fuzz.yaml").ok()) std::abort();
  return 0;
}
