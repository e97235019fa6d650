#include "calib/calib_command.h"

#include <iostream>

#include "common/util/cli.h"

namespace mocap {

int RunCalibCommand(int argc, char** argv) {
  po::options_description options("mocap-calib options");
  const auto vm = ParseCommandLineOrExit(argc, argv, 1, "mocap-calib",
                                         "Usage: mocap-calib SUBCOMMAND [options]", options);
  std::cerr << "mocap-calib: no sub-command given" << std::endl;
  return 2;
}

}  // namespace mocap
