// Test helper: parses a BVH (ours) and runs its forward kinematics, R = Rz * Rx * Ry per joint in
// channel order "Zrotation Xrotation Yrotation", positions then rotations for the ROOT.
// Units: as the file (BVH coordinates, Y up). Failure: a gtest failure on a file it cannot read.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <sstream>
#include <string>
#include <vector>

namespace mocap::testing {

struct FkJoint {
  std::string name;
  int parent = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<std::string> channels;
  std::vector<int> children;
  bool has_end_site = false;
  Eigen::Vector3d end_offset = Eigen::Vector3d::Zero();
};

struct FkBvh {
  std::vector<FkJoint> joints;  // file order; [0] is the ROOT
  int frames = 0;
  double frame_time = 0;
  std::vector<std::vector<double>> motion;
};

inline FkBvh ParseFkBvh(const std::string& text) {
  FkBvh bvh;
  std::istringstream in(text);
  std::vector<int> stack;  // open joints; -2 marks an End Site block
  std::string word;
  bool end_site_next = false;
  while (in >> word) {
    if (word == "ROOT" || word == "JOINT") {
      FkJoint joint;
      in >> joint.name;
      joint.parent = stack.empty() ? -1 : stack.back();
      bvh.joints.push_back(joint);
      if (joint.parent >= 0) bvh.joints[joint.parent].children.push_back(bvh.joints.size() - 1);
    } else if (word == "End") {
      in >> word;  // Site
      end_site_next = true;
    } else if (word == "{") {
      stack.push_back(end_site_next ? -2 : static_cast<int>(bvh.joints.size()) - 1);
      end_site_next = false;
    } else if (word == "}") {
      stack.pop_back();
    } else if (word == "OFFSET") {
      Eigen::Vector3d o;
      in >> o.x() >> o.y() >> o.z();
      if (stack.back() == -2) {
        const int owner = stack[stack.size() - 2];
        bvh.joints[owner].has_end_site = true;
        bvh.joints[owner].end_offset = o;
      } else {
        bvh.joints[stack.back()].offset = o;
      }
    } else if (word == "CHANNELS") {
      int n = 0;
      in >> n;
      for (int i = 0; i < n; ++i) {
        in >> word;
        bvh.joints[stack.back()].channels.push_back(word);
      }
    } else if (word == "Frames:") {
      in >> bvh.frames;
    } else if (word == "Time:") {
      in >> bvh.frame_time;
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        std::istringstream row(line);
        bvh.motion.emplace_back();
        for (double v; row >> v;) bvh.motion.back().push_back(v);
      }
    }
  }
  return bvh;
}

struct FkPose {
  std::vector<Eigen::Vector3d> head;      // [joint] position
  std::vector<Eigen::Matrix3d> rotation;  // [joint] global rotation
};

inline FkPose RunFk(const FkBvh& bvh, int frame) {
  FkPose pose;
  const std::vector<double>& row = bvh.motion[frame];
  size_t next = 0;
  for (const FkJoint& joint : bvh.joints) {
    Eigen::Vector3d translation = joint.offset;
    Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
    for (const std::string& channel : joint.channels) {
      const double v = row[next++];
      const double rad = v * M_PI / 180;
      if (channel == "Xposition") translation.x() = v;
      if (channel == "Yposition") translation.y() = v;
      if (channel == "Zposition") translation.z() = v;
      if (channel == "Xrotation") local = local * Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitX());
      if (channel == "Yrotation") local = local * Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitY());
      if (channel == "Zrotation") local = local * Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitZ());
    }
    if (joint.parent < 0) {
      pose.head.push_back(translation);
      pose.rotation.push_back(local);
    } else {
      pose.head.push_back(pose.head[joint.parent] + pose.rotation[joint.parent] * translation);
      pose.rotation.push_back(pose.rotation[joint.parent] * local);
    }
  }
  EXPECT_EQ(next, row.size()) << "frame " << frame << ": channel count";
  return pose;
}

// The bone of `joint` (head to tail) in the pose: to its children's heads, or its End Site.
inline Eigen::Vector3d FkBone(const FkBvh& bvh, const FkPose& pose, int joint) {
  const FkJoint& j = bvh.joints[joint];
  const Eigen::Vector3d rest = j.has_end_site ? j.end_offset : bvh.joints[j.children[0]].offset;
  return pose.rotation[joint] * rest;
}

}  // namespace mocap::testing
