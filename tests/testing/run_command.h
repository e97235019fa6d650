// Test helper: runs a shell command, captures its standard output (redirect stderr in the command
// itself, e.g. "... 2>&1") and its exit code (-1 when it did not exit normally).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace mocap::testing {

struct CommandResult {
  int exit_code;
  std::string output;
};

inline CommandResult RunCommand(const std::string& command) {
  std::array<char, 4096> buffer;
  std::string output;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) output += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

}  // namespace mocap::testing
