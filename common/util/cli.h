// Command-line handling shared by every executable, on top of Boost.Program_options.
// Contract of every mocap-* command: `--help` prints the usage and exits 0; an unknown flag or a
// malformed value prints one line "<program>: <error> (try --help)" to stderr and exits 2.
#pragma once

#include <boost/program_options.hpp>
#include <string>
#include <vector>

namespace mocap {

namespace po = boost::program_options;

// Parses argv[first..argc) against `options`. Adds `--help` itself. Returns the variables map;
// exits the process (0 for --help, 2 for a usage error) where the contract above says so.
// `positional` may be null; `usage` is printed above the option table for --help.
po::variables_map ParseCommandLineOrExit(int argc, const char* const* argv, int first,
                                         const std::string& program, const std::string& usage,
                                         po::options_description options,
                                         const po::positional_options_description* positional =
                                             nullptr);

// Prints "<program>: <message>" to stderr and returns exit code 2 (a usage error).
int UsageError(const std::string& program, const std::string& message);

}  // namespace mocap
