// libFuzzer target: the wire protocol decoder on arbitrary bytes (every frame it accepts must
// re-encode).
#include <cstddef>
#include <cstdint>

#include "common/protocol/codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  size_t offset = 0;
  while (offset < size) {
    const mocap::protocol::DecodeResult result = mocap::protocol::Decode(data + offset, size - offset);
    if (result.status != mocap::protocol::DecodeStatus::kComplete) break;
    std::vector<uint8_t> again;
    if (!mocap::protocol::EncodeTo(result.message, &again)) __builtin_trap();
    offset += result.bytes_consumed;
  }
  return 0;
}
