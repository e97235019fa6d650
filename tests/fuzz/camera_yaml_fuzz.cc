// libFuzzer target: the camera YAML reader (OpenCV FileStorage underneath) on arbitrary text.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/camera/camera_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)mocap::ReadCameraFromString(std::string(reinterpret_cast<const char*>(data), size),
                                    "fuzz.yaml");
  return 0;
}
