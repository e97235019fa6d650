// Writes a MarkerTake as a BVH file of translating joints, which Blender, Maya and MotionBuilder
// load as an armature whose bones follow the markers.
//
// Hierarchy: ROOT (see BvhRoot) with 3 position channels; under it one JOINT per marker (named
// as the marker) with 3 position channels and an End Site. A joint's OFFSET is the marker's
// mean position relative to the root over the frames where both are known (its rest pose); its
// channels are its full position relative to the root in each frame (they replace the OFFSET).
// When the root is the reference marker, that marker is the root and has no joint of its own.
// Frame Time is the real period (1 / take.frame_rate_hz); every frame of the take is written.
//
// Units and frames: the take's units. BVH is Y up: a Z-up take (ours) is written as
// (x, z, -y), so an importer that converts BVH's Y up to its own up axis (Blender's default)
// recovers the original coordinates.
// Missing: BVH cannot say "missing". A missing marker is written at its rest OFFSET (it rides
// with the root); a missing root is the centroid of whatever root markers are seen, else of all
// seen markers, else its last position. TRC, C3D and CSV carry the true gaps.
// Failure: WriteBvhFile returns an Error naming the path; the file is written atomically.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

struct BvhOptions {
  std::optional<int> reference_marker;  // the marker set's reference: the root when given
};

// The root: the reference marker; else the centroid of the pelvis markers LFWT RFWT LBWT RBWT
// that the take has (all four needed); else the centroid of all markers.
struct BvhRoot {
  std::string name;          // the reference marker's name, "pelvis" or "centroid"
  std::vector<int> markers;  // the markers whose centroid it is (one: the reference)
};
BvhRoot ChooseBvhRoot(const MarkerTake& take, const BvhOptions& options);

void WriteBvh(std::ostream& out, const MarkerTake& take, const BvhOptions& options = {});
Status WriteBvhFile(const std::string& path, const MarkerTake& take,
                    const BvhOptions& options = {});

}  // namespace mocap
