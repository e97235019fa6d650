// Interoperability: Blender's own BVH importer (Debian's blender, headless) loads our BVH of the
// CMU walk: frame count, joint names and marker positions on several frames. Skipped (with the
// reason) when blender is not installed; scripts/setup installs it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "common/formats/bvh_writer.h"
#include "common/formats/c3d_reader.h"
#include "common/formats/motion_analysis.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

bool HaveBlender() { return std::system("command -v blender >/dev/null 2>&1") == 0; }

// Runs `command`, returning its exit status and output (stdout and stderr).
int RunCommand(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) *output += buffer;
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(BlenderBvh, ImportsTheCmuWalk) {
  if (!HaveBlender()) GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  auto take = ReadC3dFile(MOCAP_SOURCE_DIR "/data/takes/07_01.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  // A hole, as a real take has: Blender must still get every frame.
  take->positions[10][3] = MarkerTake::Missing();
  const fs::path dir = fs::temp_directory_path() / ("mocap_blender_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string bvh = (dir / "walk.bvh").string();
  ASSERT_TRUE(WriteBvhFile(bvh, *take).ok());

  const BvhRoot root = ChooseBvhRoot(*take, {});
  nlohmann::json expected;
  expected["frames"] = take->frame_count();
  expected["fps"] = take->frame_rate_hz;
  // mm. Blender poses bones in float32 through rest matrices and quaternions: about 0.04 mm at
  // 2 m from the origin (2e-5 relative) here; a wrong offset convention would be off by 100s of mm.
  expected["tolerance"] = 0.1;
  std::vector<std::string> joints = {root.name};
  for (const std::string& name : take->marker_names) joints.push_back(name);
  expected["joints"] = joints;
  for (int f : {0, 1, 157, take->frame_count() - 1}) {
    for (int m : {0, 7, 20, 40}) {
      if (!take->IsVisible(f, m)) continue;
      const Eigen::Vector3d& p = take->positions[f][m];
      expected["positions"].push_back(
          {{"frame", f}, {"joint", take->marker_names[m]}, {"xyz", {p.x(), p.y(), p.z()}}});
    }
  }
  const std::string expected_path = (dir / "expected.json").string();
  std::ofstream(expected_path) << expected.dump();

  std::string output;
  const int status = RunCommand("blender -b --factory-startup --python-exit-code 1 --python " MOCAP_SOURCE_DIR
                         "/tests/interop/blender_bvh.py -- " + bvh + " " + expected_path,
                         &output);
  EXPECT_EQ(status, 0) << output;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("blender: ", 0) == 0) std::cout << line << "\n";  // the figures, for the log
  }
  EXPECT_NE(output.find("blender: OK"), std::string::npos) << output;
  if (!HasFailure()) fs::remove_all(dir);  // kept for a look when it failed
}

// The rotational skeleton (bvh_writer.h): Blender's importer builds the bone tree, and its pose
// bones point where the markers say on several frames.
TEST(BlenderBvh, ImportsTheRotationalSkeletonOfTheCmuWalk) {
  if (!HaveBlender()) GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  auto take = ReadC3dFile(MOCAP_SOURCE_DIR "/data/takes/07_01.c3d");
  ASSERT_TRUE(take.ok()) << take.error();
  auto set = ReadMarkerSetFile(MOCAP_SOURCE_DIR "/data/markersets/cmu41.yaml");
  ASSERT_TRUE(set.ok()) << set.error();
  BvhOptions options;
  options.skeleton = BvhSkeleton::kRotational;
  options.bones = BonesInTake(*set, *take);
  const fs::path dir =
      fs::temp_directory_path() / ("mocap_blender_rot_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string bvh = (dir / "walk_rotational.bvh").string();
  ASSERT_TRUE(WriteBvhFile(bvh, *take, options).ok());

  const std::vector<BvhTreeJoint> tree = BuildBvhTree(*take, options);
  nlohmann::json expected;
  expected["frames"] = take->frame_count();
  expected["fps"] = take->frame_rate_hz;
  expected["tolerance"] = 0.1;
  // Blender poses in float32 through rest matrices and quaternions; a wrong rotation order or
  // sign would be off by tenths of a radian.
  expected["direction_tolerance_rad"] = 1e-3;
  std::vector<std::string> joints = {ChooseBvhRoot(*take, options).name};
  for (const BvhTreeJoint& j : tree) joints.push_back(take->marker_names[j.marker]);
  expected["joints"] = joints;
  expected["directions"] = nlohmann::json::array();
  for (int f : {0, 1, 157, take->frame_count() - 1}) {
    for (const BvhTreeJoint& j : tree) {
      if (j.from_marker < 0 || !take->IsVisible(f, j.marker) ||
          !take->IsVisible(f, j.from_marker)) {
        continue;
      }
      const Eigen::Vector3d d = take->positions[f][j.marker] - take->positions[f][j.from_marker];
      expected["directions"].push_back(
          {{"frame", f}, {"joint", take->marker_names[j.marker]}, {"dir", {d.x(), d.y(), d.z()}}});
    }
  }
  const std::string expected_path = (dir / "expected.json").string();
  std::ofstream(expected_path) << expected.dump();

  std::string output;
  const int status =
      RunCommand("blender -b --factory-startup --python-exit-code 1 --python " MOCAP_SOURCE_DIR
                 "/tests/interop/blender_bvh.py -- " +
                     bvh + " " + expected_path,
                 &output);
  EXPECT_EQ(status, 0) << output;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("blender: ", 0) == 0) std::cout << line << "\n";
  }
  EXPECT_NE(output.find("blender: OK"), std::string::npos) << output;
  if (!HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace mocap
