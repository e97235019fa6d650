// libFuzzer target: the MATLAB toolbox Extrinsic.txt reader on arbitrary text.
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "common/camera/matlab_extrinsic.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  (void)mocap::ParseMatlabExtrinsic(in, "Extrinsic.txt", 320, 240);
  return 0;
}
