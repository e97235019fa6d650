// End to end: scripts/demo on a short slice of the CMU walk with 3 cameras — real mocap-server
// and mocap-client processes over loopback TCP — then the report it wrote is checked.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace {

// The test: 1 s of the walk (120 frames), 3 cameras of the default rig (640x480, 25 mm
// markers, noise-free). Measured: 0.63 mm RMS, 0 swaps, 24% of the samples lost (with 3
// cameras, a marker merged with a neighbour in one of them is left with 2 views or fewer).
TEST(DemoEndToEnd, OneSecondThreeCamerasNoiseFree) {
  const std::string out = ::testing::TempDir() + "/demo_e2e";
  std::filesystem::remove_all(out);
  const std::string build_dir = std::filesystem::path(MOCAP_BIN_DIR).parent_path().string();
  const std::string command = "MOCAP_DEMO_SKIP_BUILD=1 BUILD_DIR='" + build_dir + "' '" +
                              MOCAP_SOURCE_DIR + "/scripts/demo' --cameras 3 --frames 120 --out '" +
                              out + "' > '" + out + ".log' 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream log(out + ".log");
  const std::string log_text((std::istreambuf_iterator<char>(log)), {});
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log_text;

  std::ifstream in(out + "/report.json");
  ASSERT_TRUE(in) << "no report.json\n" << log_text;
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["cameras"].get<int>(), 3);
  EXPECT_EQ(report["frames_in_result"].get<int>(), 120) << log_text;
  EXPECT_EQ(report["frames_lost"].get<int>(), 0);
  EXPECT_EQ(report["markers"].get<int>(), 41);
  EXPECT_LT(report["rms_error_mm"].get<double>(), 1.0) << log_text;
  EXPECT_LT(report["markers_lost_samples"].get<int>(),
            0.3 * report["observable_samples"].get<int>())
      << log_text;
  EXPECT_EQ(report["identity_swaps"].get<int>(), 0);
  EXPECT_TRUE(std::filesystem::exists(out + "/take.csv"));
}

}  // namespace
