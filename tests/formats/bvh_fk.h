// Test helper: reads a BVH with common/formats/bvh_reader.h and runs its forward kinematics,
// R = Rz * Rx * Ry per joint in channel order "Zrotation Xrotation Yrotation", positions then
// rotations for the ROOT (any channel order is applied as written).
// Units: as the file (BVH coordinates, Y up). Failure: a gtest failure on a file it cannot read.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "common/formats/bvh_reader.h"

namespace mocap::testing {

using FkBvh = BvhMotion;

inline BvhMotion ParseFkBvh(const std::string& text) {
  std::istringstream in(text);
  StatusOr<BvhMotion> bvh = ReadBvh(in, "written.bvh");
  if (!bvh.ok()) {
    ADD_FAILURE() << bvh.error();
    return {};
  }
  return std::move(*bvh);
}

struct FkPose {
  std::vector<Eigen::Vector3d> head;      // [joint] position
  std::vector<Eigen::Matrix3d> rotation;  // [joint] global rotation
};

inline FkPose RunFk(const BvhMotion& bvh, int frame) {
  FkPose pose;
  const std::vector<double>& row = bvh.frames[frame];
  for (const BvhJoint& joint : bvh.joints) {
    Eigen::Vector3d translation = joint.offset;
    Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      const double v = row[joint.first_channel + c];
      const double rad = v * M_PI / 180;
      switch (joint.channels[c]) {
        case BvhChannel::kXposition:
          translation.x() = v;
          break;
        case BvhChannel::kYposition:
          translation.y() = v;
          break;
        case BvhChannel::kZposition:
          translation.z() = v;
          break;
        case BvhChannel::kXrotation:
          local = local * Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitX());
          break;
        case BvhChannel::kYrotation:
          local = local * Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitY());
          break;
        case BvhChannel::kZrotation:
          local = local * Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ());
          break;
      }
    }
    if (joint.parent < 0) {
      pose.head.push_back(translation);
      pose.rotation.push_back(local);
    } else {
      pose.head.push_back(pose.head[joint.parent] + pose.rotation[joint.parent] * translation);
      pose.rotation.push_back(pose.rotation[joint.parent] * local);
    }
  }
  return pose;
}

// A joint's rest bone (head to tail): its End Site's OFFSET, else its first child's.
inline Eigen::Vector3d RestBone(const BvhMotion& bvh, int joint) {
  const BvhJoint& j = bvh.joints[joint];
  return j.end_site ? *j.end_site : bvh.joints[j.children[0]].offset;
}

// The bone of `joint` (head to tail) in the pose: to its children's heads, or its End Site.
inline Eigen::Vector3d FkBone(const BvhMotion& bvh, const FkPose& pose, int joint) {
  return pose.rotation[joint] * RestBone(bvh, joint);
}

}  // namespace mocap::testing
