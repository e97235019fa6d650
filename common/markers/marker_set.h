// A marker set: the names of the markers on the actor, the bones between them (pairs of marker
// indices, drawn by the renderer and used by the motion analyzer), and an optional reference
// marker (the BVH root). Marker indices are positions in `names`.
//
// YAML form (OpenCV FileStorage):
//   markers: [LFHD, RFHD, ...]
//   bones: [[LFHD, RFHD], ...]        # name pairs
//   reference: LFHD                   # optional
// Failure: readers return an Error naming the file and what is wrong (unknown bone end,
// duplicate name, too many markers).
#pragma once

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

  int size() const { return static_cast<int>(names.size()); }
  // Index of `name`, or -1.
  int IndexOf(const std::string& name) const;
  bool operator==(const MarkerSet& o) const {
    return names == o.names && bones == o.bones && reference == o.reference;
  }
};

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
