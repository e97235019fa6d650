// `mocap-calib import-matlab Extrinsic.txt --image-size WxH -o cam.yaml`.
#include "calib/board.h"
#include "calib/commands.h"
#include "calib/rig_summary.h"
#include "common/camera/camera_io.h"
#include "common/camera/matlab_extrinsic.h"

namespace mocap::calib {

int RunImportMatlab(int argc, char** argv) {
  const std::string sub = "import-matlab";
  std::string input, size, output;
  CommonFlags common;
  po::options_description options("mocap-calib import-matlab options");
  options.add_options()
      ("input", po::value(&input)->required()->value_name("Extrinsic.txt"),
       "the MATLAB toolbox export (translation in mm, rotation, fc, cc)")
      ("image-size", po::value(&size)->required()->value_name("WxH"), "image size (px)")
      ("output,o", po::value(&output)->required()->value_name("cam.yaml"), "camera file to write");
  AddCommonFlags(options, &common);
  po::positional_options_description positional;
  positional.add("input", 1);
  ParseCommandLineOrExit(argc, argv, 2, "mocap-calib " + sub,
                         "Usage: mocap-calib import-matlab Extrinsic.txt --image-size WxH -o cam.yaml\n"
                         "The camera file keeps the millimetres of Extrinsic.txt (units: mm).",
                         options, &positional);
  auto image_size = ParseImageSize(size);
  if (!image_size) return UsageError("mocap-calib " + sub, image_size.error());
  auto camera = ReadMatlabExtrinsicFile(input, image_size->width, image_size->height);
  if (!camera) return Fail(sub, camera.error());
  Status written = WriteCameraFile(output, *camera);
  if (!written) return Fail(sub, written.error());
  const std::vector<NamedCamera> named = {{CameraNameFromPath(output), *camera}};
  nlohmann::json json = CameraJson(named[0]);
  json["output"] = output;
  PrintSummary(common, json, "wrote " + output + "\n" + RigSummaryText(named));
  return 0;
}

}  // namespace mocap::calib
