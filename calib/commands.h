// The sub-commands of `mocap-calib`, one file each (cmd_<name>.cc), and what they share.
//
// Each Run* function takes the whole argv (argv[1] is the sub-command name) and returns the
// process exit code: 0 success, 2 usage error (unknown flag, malformed value, --help exits 0),
// 1 any other failure with one line "mocap-calib SUB: <what failed, naming the file>" on stderr.
// Progress lines go to stderr; the human summary, or with --json one JSON object, to stdout.
// Output files are written atomically (no partial file on failure).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "common/util/cli.h"

namespace mocap::calib {

int RunIntrinsic(int argc, char** argv);
int RunLive(int argc, char** argv);
int RunExtrinsic(int argc, char** argv);
int RunRig(int argc, char** argv);
int RunImportMatlab(int argc, char** argv);
int RunCheck(int argc, char** argv);
int RunSynthRig(int argc, char** argv);

// Flags every sub-command has.
struct CommonFlags {
  bool json = false;
  std::string report_png;  // empty: no report
};
void AddCommonFlags(po::options_description& options, CommonFlags* flags);

// Prints "mocap-calib SUB: message" to stderr, returns 1.
int Fail(const std::string& sub, const std::string& message);
// Prints the JSON summary (with --json) or the human text to stdout.
void PrintSummary(const CommonFlags& flags, const nlohmann::json& json, const std::string& text);
// Parses "X,Y,Z".
bool ParseVector3(const std::string& text, double* x, double* y, double* z);

}  // namespace mocap::calib
