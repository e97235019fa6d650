// `mocap-calib check --camera DIR/*.yaml | DIR`: loads a rig and prints a summary.
#include <filesystem>

#include "calib/commands.h"
#include "calib/report.h"
#include "calib/rig_summary.h"
#include "common/camera/camera_io.h"

namespace mocap::calib {

int RunCheck(int argc, char** argv) {
  const std::string sub = "check";
  std::vector<std::string> inputs;
  CommonFlags common;
  po::options_description options("mocap-calib check options");
  options.add_options()
      ("camera", po::value(&inputs)->multitoken()->required()->value_name("FILE.yaml|DIR"),
       "camera files, or a folder of them (a rig); may be repeated");
  AddCommonFlags(options, &common);
  po::positional_options_description positional;
  positional.add("camera", -1);
  ParseCommandLineOrExit(argc, argv, 2, "mocap-calib " + sub,
                         "Usage: mocap-calib check --camera DIR/*.yaml  (or a folder)", options,
                         &positional);
  std::vector<NamedCamera> cameras;
  for (const std::string& input : inputs) {
    std::error_code ec;
    if (std::filesystem::is_directory(input, ec)) {
      auto rig = ReadRig(input);
      if (!rig) return Fail(sub, rig.error());
      cameras.insert(cameras.end(), rig->begin(), rig->end());
      continue;
    }
    auto camera = ReadCameraFile(input);
    if (!camera) return Fail(sub, camera.error());
    cameras.push_back({CameraNameFromPath(input), *camera});
  }
  if (!common.report_png.empty()) {
    Status drawn = WriteRigTopViewPng(common.report_png, cameras, {});
    if (!drawn) return Fail(sub, drawn.error());
  }
  PrintSummary(common, RigSummaryJson(cameras),
               std::to_string(cameras.size()) + " camera(s)\n" + RigSummaryText(cameras));
  return 0;
}

}  // namespace mocap::calib
