// The command-line contract of every executable: --help exits 0 with a usage text, an unknown
// flag exits 2 with a one-line error.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>

#include "tests/testing/run_command.h"

namespace {

using mocap::testing::CommandResult;
using mocap::testing::RunCommand;

class CommandLine : public ::testing::TestWithParam<const char*> {};

TEST_P(CommandLine, HelpExitsZero) {
  const CommandResult run =
      RunCommand(std::string(MOCAP_BIN_DIR) + "/" + GetParam() + " --help 2>&1");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("sage"), std::string::npos) << run.output;
}

TEST_P(CommandLine, UnknownFlagExitsTwoWithOneLine) {
  const CommandResult run =
      RunCommand(std::string(MOCAP_BIN_DIR) + "/" + GetParam() + " --no-such-flag 2>&1");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
}

INSTANTIATE_TEST_SUITE_P(Executables, CommandLine,
                         ::testing::Values("mocap-server", "mocap-client", "mocap-calib",
                                           "mocap-studio", "mocap-face"));

}  // namespace
