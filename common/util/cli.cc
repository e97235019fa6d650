#include "common/util/cli.h"

#include <iostream>

namespace mocap {

po::variables_map ParseCommandLineOrExit(int argc, const char* const* argv, int first,
                                         const std::string& program, const std::string& usage,
                                         po::options_description options,
                                         const po::positional_options_description* positional) {
  options.add_options()("help,h", "print this help and exit");
  po::variables_map vm;
  try {
    const std::vector<std::string> args(argv + first, argv + argc);
    auto parser = po::command_line_parser(args).options(options);
    if (positional != nullptr) parser.positional(*positional);
    po::store(parser.run(), vm);
    if (vm.count("help") != 0) {
      std::cout << usage << "\n\n" << options << std::endl;
      std::exit(0);
    }
    po::notify(vm);
  } catch (const po::error& e) {
    std::exit(UsageError(program, std::string(e.what()) + " (try --help)"));
  }
  return vm;
}

int UsageError(const std::string& program, const std::string& message) {
  std::cerr << program << ": " << message << std::endl;
  return 2;
}

}  // namespace mocap
