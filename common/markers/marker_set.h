// A marker set: the names of the markers on the actor, the bones between them (pairs of marker
// indices, drawn by the renderer and used by the motion analyzer), an optional reference
// marker (the BVH root), and an optional pose: where the markers were on the actor in one
// static pose (metres, any frame: only distances between its markers are used; the labeller
// knows the bones' lengths from it before any group). Marker indices are positions in `names`.
//
// YAML form (OpenCV FileStorage):
//   markers: [LFHD, RFHD, ...]
//   bones: [[LFHD, RFHD], ...]        # name pairs
//   reference: LFHD                   # optional
//   pose_m: [[LFHD, 0.12, -0.34, 1.71], ...]   # optional; markers may be left out
// Failure: readers return an Error naming the file and what is wrong (unknown bone end,
// duplicate name, too many markers, a pose entry that is not a marker and three finite numbers).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "common/util/status.h"

namespace mocap {

constexpr int kMaxMarkers = 1024;
constexpr int kMaxMarkerNameLength = 64;

struct Bone {
  int from = 0;  // marker index
  int to = 0;    // marker index
  bool operator==(const Bone& o) const { return from == o.from && to == o.to; }
};

struct MarkerSet {
  std::vector<std::string> names;
  std::vector<Bone> bones;
  std::optional<int> reference;  // marker index
  // Empty (no pose), or one entry per marker: its position in the pose (metres), or nullopt.
  // Kept by the server and its journal; not sent on the wire (docs/protocol.md).
  std::vector<std::optional<Eigen::Vector3d>> pose_m;

  int size() const { return static_cast<int>(names.size()); }
  // Index of `name`, or -1.
  int IndexOf(const std::string& name) const;
  // The distance between markers a and b in the pose, when both are in it.
  std::optional<double> PoseDistanceM(int a, int b) const;
  // How many markers the pose places.
  int PosedCount() const;
  bool operator==(const MarkerSet& o) const {
    return names == o.names && bones == o.bones && reference == o.reference && pose_m == o.pose_m;
  }
};

// The distance between markers a and b of a pose (MarkerSet::pose_m), when both are in it.
std::optional<double> PoseDistanceM(const std::vector<std::optional<Eigen::Vector3d>>& pose_m,
                                    int a, int b);

// Checks limits and consistency (unique non-empty names, bone ends in range, no self bones).
Status ValidateMarkerSet(const MarkerSet& set, const std::string& source_name);

StatusOr<MarkerSet> ReadMarkerSetFile(const std::string& path);
StatusOr<MarkerSet> ReadMarkerSetFromString(const std::string& yaml, const std::string& source);
Status WriteMarkerSetFile(const std::string& path, const MarkerSet& set);

// Per marker, the index of its counterpart on the other side of the body, or -1: markers
// whose names differ only in a left/right prefix or suffix (LANK / RANK, l_ank / r_ank,
// Ankle_L / Ankle_R, LeftAnkle / RightAnkle), as in the CMU, Vicon Plug-in Gait and OpenSim sets.
// Sets often place markers asymmetrically on purpose (CMU: LFWT-LTHI 347 mm, RFWT-RTHI 213 mm),
// so a mirrored bone's length only helps choose between two candidates (the labeller's twins).
std::vector<int> MirrorMarkers(const MarkerSet& set);

// "liu:LFHD" -> "LFHD": a take's label without its subject prefix.
std::string StripSubjectPrefix(const std::string& label);

}  // namespace mocap
