#include "calib/commands.h"
namespace mocap::calib {
int RunLive(int argc, char** argv) {
  po::options_description options("mocap-calib live options");
  ParseCommandLineOrExit(argc, argv, 2, "mocap-calib live", "Usage: mocap-calib live (not yet)", options);
  return Fail("live", "not implemented yet");
}
}  // namespace mocap::calib
