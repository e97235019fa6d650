// Writes a MarkerTake as a BVH file that Blender, Maya and MotionBuilder load as an armature.
// Two skeletons (BvhOptions::skeleton):
//
// kMarkers (default): translating joints. ROOT (see BvhRoot) with 3 position channels; under it
// one JOINT per marker (named as the marker) with 3 position channels and an End Site. A joint's
// OFFSET is the marker's mean position relative to the root over the frames where both are known
// (its rest pose); its channels are its full position relative to the root in each frame (they
// replace the OFFSET). When the root is the reference marker, that marker is the root and has no
// joint of its own.
//
// kRotational: a rotational skeleton from the marker set's bones (BvhOptions::bones, take
// indices). The bones form a graph; a spanning tree is grown breadth-first from the root: from
// the reference marker when it is the root, else from the root markers (the four pelvis markers,
// or every marker for the all-markers centroid), which hang from the root point by a bone of
// their own; a marker no bone reaches hangs from the root point too. Bones that would close a
// loop (the head square, the pelvis, a foot triangle) are not in the tree. Each tree bone P->C is
// one JOINT named C (the bone that ends at C: head at P, tail at C) with CHANNELS 3 Zrotation
// Xrotation Yrotation; its children are the bones leaving C, and their OFFSET (or its End Site's,
// at a leaf) is the bone's rest vector: the median length of C - P over the take along its rest
// direction (the normalized mean of its unit directions). Joints leaving the root have OFFSET 0.
// The ROOT has 6 channels (Xposition Yposition Zposition Zrotation Xrotation Yrotation): its
// position as kMarkers', its rotation always 0, so a bone's global rotation is the product of its
// chain's channels, R = Rz * Rx * Ry per joint, angles in degrees.
// A bone's global rotation is the shortest rotation that takes its rest direction to its measured
// direction (no twist about the bone relative to its rest pose: markers on a line do not define
// one); the Euler angles are chosen, among the equivalent ones, nearest to the previous frame's.
// Joint positions follow from the fixed lengths: the directions are exact, the positions are off
// by each bone's length change along the chain.
// Missing (both): BVH cannot say "missing". kMarkers: a missing marker is written at its rest
// OFFSET (it rides with the root). kRotational: a bone with a missing end holds its previous
// global rotation (its first seen rotation before it is first seen; rest if never seen). A
// missing root is the centroid of whatever root markers are seen, else of all seen markers, else
// its last position. TRC, C3D and CSV carry the true gaps.
// Frame Time is the real period (1 / take.frame_rate_hz); every frame of the take is written.
//
// Units and frames: the take's units. BVH is Y up: a Z-up take (ours) is written as
// (x, z, -y), so an importer that converts BVH's Y up to its own up axis (Blender's default)
// recovers the original coordinates.
// Failure: WriteBvhFile returns an Error naming the path; the file is written atomically.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/formats/marker_take.h"
#include "common/markers/marker_set.h"
#include "common/util/status.h"

namespace mocap {

enum class BvhSkeleton { kMarkers, kRotational };

struct BvhOptions {
  std::optional<int> reference_marker;  // the marker set's reference: the root when given
  BvhSkeleton skeleton = BvhSkeleton::kMarkers;
  std::vector<Bone> bones;  // kRotational: the marker set's bones in take indices (BonesInTake)
};

// "markers" or "rotational"; nullopt otherwise.
std::optional<BvhSkeleton> ParseBvhSkeleton(const std::string& name);

// The root: the reference marker; else the centroid of the pelvis markers LFWT RFWT LBWT RBWT
// that the take has (all four needed); else the centroid of all markers.
struct BvhRoot {
  std::string name;          // the reference marker's name, "pelvis" or "centroid"
  std::vector<int> markers;  // the markers whose centroid it is (one: the reference)
};
BvhRoot ChooseBvhRoot(const MarkerTake& take, const BvhOptions& options);

// kRotational's tree, in the order the joints are written (depth first).
struct BvhTreeJoint {
  int marker = 0;        // C: the joint's name and the bone's tail
  int from_marker = -1;  // P: the bone's head; -1 = the root point
  int parent = -1;       // index of the parent joint in the tree; -1 = the ROOT
};
std::vector<BvhTreeJoint> BuildBvhTree(const MarkerTake& take, const BvhOptions& options);

void WriteBvh(std::ostream& out, const MarkerTake& take, const BvhOptions& options = {});
Status WriteBvhFile(const std::string& path, const MarkerTake& take,
                    const BvhOptions& options = {});

}  // namespace mocap
