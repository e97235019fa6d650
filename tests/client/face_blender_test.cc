// Interoperability: Blender's own BVH importer loads a mocap-face take (tests/interop's
// blender_bvh.py): frame count, joint names (the nose as root), positions, frame rate; a lost
// marker keeps its last position. Skipped (with the reason) when blender is not installed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "client/face/face_take.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

int RunCommand(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) *output += buffer;
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(FaceBlender, ImportsAFaceTake) {
  if (std::system("command -v blender >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  }
  FaceTake take;
  take.marker_names = {"nose", "chin", "mouth_left"};
  constexpr int kFrames = 50;
  for (int f = 0; f < kFrames; ++f) {
    take.time_s.push_back(f * 0.04);
    const float s = static_cast<float>(std::sin(f * 0.2));
    take.positions.push_back(
        {cv::Point2f(0, 0), cv::Point2f(2 * s, -120 + 10 * s), cv::Point2f(-60 + 5 * s, -70)});
  }
  take.positions[20][1] = std::nullopt;  // lost: the BVH keeps frame 19's position
  const fs::path dir =
      fs::temp_directory_path() / ("mocap_face_blender_" + std::to_string(getpid()));
  fs::create_directories(dir);
  StatusOr<std::string> stem = SaveFaceTake(dir.string(), take);
  ASSERT_TRUE(stem.ok()) << stem.error();

  nlohmann::json expected;
  expected["frames"] = kFrames;
  expected["fps"] = 25.0;
  expected["tolerance"] = 0.01;
  expected["joints"] = take.marker_names;
  for (int f : {0, 7, 20, kFrames - 1}) {
    for (int m : {1, 2}) {
      const cv::Point2f p =
          take.positions[f][m] ? *take.positions[f][m] : *take.positions[f - 1][m];
      // BVH (x, y up, 0) -> Blender's Z up: (x, 0, y).
      expected["positions"].push_back(
          {{"frame", f}, {"joint", take.marker_names[m]}, {"xyz", {p.x, 0.0, p.y}}});
    }
  }
  const std::string expected_path = (dir / "expected.json").string();
  std::ofstream(expected_path) << expected.dump();
  std::string output;
  const int status =
      RunCommand("blender -b --factory-startup --python-exit-code 1 --python " MOCAP_SOURCE_DIR
                 "/tests/interop/blender_bvh.py -- " +
                     *stem + ".bvh " + expected_path,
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
