#include "server/server_command.h"

#include <iostream>

#include "common/util/cli.h"

namespace mocap {

int RunServerCommand(int argc, char** argv) {
  po::options_description options("mocap-server options");
  options.add_options()
      ("port", po::value<int>()->default_value(7878), "TCP port to listen on")
      ("bind", po::value<std::string>()->default_value("0.0.0.0"), "address to listen on");
  const auto vm = ParseCommandLineOrExit(argc, argv, 1, "mocap-server",
                                         "Usage: mocap-server [options]", options);
  std::cerr << "mocap-server: the server is not built yet (protocol/server issue)" << std::endl;
  return 1;
}

}  // namespace mocap
