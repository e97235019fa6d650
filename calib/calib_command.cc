#include "calib/calib_command.h"

#include <cstring>
#include <iostream>
#include <string>

#include "calib/commands.h"
#include "common/util/cli.h"

namespace mocap {
namespace {

struct SubCommand {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

constexpr SubCommand kSubCommands[] = {
    {"intrinsic", calib::RunIntrinsic, "calibrate one camera from chessboard images"},
    {"live", calib::RunLive, "calibrate a webcam interactively (space: snapshot, Esc: done)"},
    {"extrinsic", calib::RunExtrinsic, "set a camera's pose from one view of the board"},
    {"rig", calib::RunRig, "calibrate several cameras together (bundle adjustment)"},
    {"import-matlab", calib::RunImportMatlab, "convert the original system's Extrinsic.txt"},
    {"check", calib::RunCheck, "summarise a rig: sizes, focal lengths, positions, baselines"},
    {"synth-rig", calib::RunSynthRig, "write a virtual rig of cameras on a circle"},
};

void PrintUsage(std::ostream& out) {
  out << "Usage: mocap-calib SUBCOMMAND [options]   (mocap-calib SUBCOMMAND --help for its flags)\n\n"
         "Sub-commands:\n";
  for (const SubCommand& s : kSubCommands) {
    std::string name = s.name;
    name.resize(15, ' ');
    out << "  " << name << s.summary << "\n";
  }
  out << "\nEvery sub-command prints a short summary; --json prints it as JSON, "
         "--report FILE.png draws it.\nSee docs/calibration.md.\n";
}

}  // namespace

int RunCalibCommand(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(std::cerr);
    return UsageError("mocap-calib", "no sub-command given (try --help)");
  }
  const std::string sub = argv[1];
  if (sub == "--help" || sub == "-h" || sub == "help") {
    PrintUsage(std::cout);
    return 0;
  }
  for (const SubCommand& s : kSubCommands) {
    if (sub == s.name) return s.run(argc, argv);
  }
  return UsageError("mocap-calib", "unknown sub-command '" + sub + "' (try --help)");
}

}  // namespace mocap
