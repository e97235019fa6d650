// Entry point of `mocap-server`: parses the command line and runs. Returns the process exit code
// (0 success, 2 usage error, 1 any other failure, with a message on stderr naming what failed).
#pragma once

namespace mocap {

int RunServerCommand(int argc, char** argv);

}  // namespace mocap
