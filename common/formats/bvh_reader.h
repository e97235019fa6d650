// Reader of BVH (Biovision Hierarchy) motion files, as common/formats/bvh_writer.h writes them and
// as Blender, MotionBuilder and the CMU database export them:
//
//   HIERARCHY
//   ROOT pelvis
//   {
//     OFFSET 0 0 0
//     CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
//     JOINT LFWT                       (the rest of the line is the name: it may hold spaces)
//     {
//       OFFSET 1.5 0 -2
//       CHANNELS 3 Zrotation Xrotation Yrotation
//       End Site
//       {
//         OFFSET 0 10 0
//       }
//     }
//   }
//   MOTION
//   Frames: 2
//   Frame Time: 0.008333333
//   0 0 0 0 0 0 10 20 30
//   ...                                (one row per frame, one number per channel in file order)
//
// One ROOT; every joint has an OFFSET (first) and a CHANNELS line (0 to 6 distinct channels),
// then its JOINTs and at most one End Site, in any order. Keywords are case-sensitive; tokens are
// separated by spaces or tabs; a '{' or '}' may also end a ROOT/JOINT/End Site line. Blank lines
// are skipped; lines may end in CRLF. "Frames:" must equal the number of rows that follow; every
// number must be finite and a row must hold exactly the channel count. Frame Time > 0 (seconds).
//
// Units and frames: as in the file (BVH is Y up; our writer writes a Z-up take as (x, z, -y));
// rotations in degrees. Nothing is converted.
// Limits, checked before anything is allocated for them: lines of at most kMaxBvhLineBytes,
// kMaxBvhJoints joints (ROOT and JOINTs; End Sites not counted), kMaxBvhFrames frames, and
// frames x channels at most kMaxBvhValues numbers.
// Threading: pure functions; reentrant.
// Failure: an Error naming the source, the line number and what is wrong.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "common/util/status.h"

namespace mocap {

constexpr std::size_t kMaxBvhLineBytes = 1 << 20;
constexpr int kMaxBvhJoints = 4096;
constexpr int kMaxBvhFrames = 10'000'000;
constexpr std::size_t kMaxBvhValues = std::size_t{1} << 27;  // 1 GiB of doubles

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

// "Xposition" ... "Zrotation"; nullopt for anything else.
std::optional<BvhChannel> ParseBvhChannel(const std::string& name);
const char* BvhChannelName(BvhChannel channel);

struct BvhJoint {
  std::string name;
  int parent = -1;                                   // index in BvhMotion::joints; -1 for the ROOT
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // from the parent, in the parent's frame
  std::vector<BvhChannel> channels;                  // in file (and row) order
  int first_channel = 0;                             // its first value's index in a row
  std::vector<int> children;                         // joint indices, in file order
  std::optional<Eigen::Vector3d> end_site;           // the End Site's OFFSET
};

struct BvhMotion {
  std::vector<BvhJoint> joints;  // file order (depth first); [0] is the ROOT
  int channel_count = 0;         // sum over the joints
  double frame_time_s = 0;
  std::vector<std::vector<double>> frames;  // [frame][channel]

  int frame_count() const { return static_cast<int>(frames.size()); }
  // Index of the joint called `name`, or -1.
  int IndexOf(const std::string& name) const;
};

StatusOr<BvhMotion> ReadBvh(std::istream& in, const std::string& source_name);
StatusOr<BvhMotion> ReadBvhFile(const std::string& path);

}  // namespace mocap
