// libFuzzer target: the C3D reader on arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "common/formats/c3d_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto take = mocap::ParseC3d(
      std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.c3d");
  if (take.ok() && take->frame_count() > 0 &&
      static_cast<int>(take->positions[0].size()) != take->marker_count())
    __builtin_trap();
  return 0;
}
