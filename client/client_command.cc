#include "client/client_command.h"

#include <iostream>

#include "common/util/cli.h"

namespace mocap {

int RunClientCommand(int argc, char** argv) {
  po::options_description options("mocap-client options");
  options.add_options()
      ("server", po::value<std::string>(), "server HOST:PORT");
  const auto vm = ParseCommandLineOrExit(argc, argv, 1, "mocap-client",
                                         "Usage: mocap-client [options]", options);
  std::cerr << "mocap-client: the client is not built yet (protocol/client issue)" << std::endl;
  return 1;
}

}  // namespace mocap
