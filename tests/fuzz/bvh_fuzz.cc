// libFuzzer target: the BVH reader (common/formats/bvh_reader.h) on arbitrary bytes. What it
// accepts must hold together (parents before children, channel offsets, row widths), else it
// aborts.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "common/formats/bvh_reader.h"

namespace {

bool Consistent(const mocap::BvhMotion& bvh) {
  int channels = 0;
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    const mocap::BvhJoint& joint = bvh.joints[j];
    if ((j == 0) != (joint.parent < 0) || joint.parent >= static_cast<int>(j)) return false;
    if (joint.first_channel != channels || joint.channels.size() > 6) return false;
    channels += static_cast<int>(joint.channels.size());
    for (int child : joint.children) {
      if (child <= static_cast<int>(j) || bvh.joints[child].parent != static_cast<int>(j))
        return false;
    }
  }
  if (channels != bvh.channel_count || !(bvh.frame_time_s > 0)) return false;
  for (const auto& row : bvh.frames) {
    if (row.size() != static_cast<size_t>(channels)) return false;
  }
  return !bvh.joints.empty() && bvh.joints.size() <= static_cast<size_t>(mocap::kMaxBvhJoints);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  const auto bvh = mocap::ReadBvh(in, "fuzz.bvh");
  if (bvh.ok() && !Consistent(*bvh)) std::abort();
  return 0;
}
