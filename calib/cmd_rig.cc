// `mocap-calib rig --board 9x6 --square S --camera NAME=GLOB ... -o DIR`: cameras that saw the
// board at the same moments (images paired in sorted order), calibrated together (calib/rig.h).
// Writes DIR/NAME.yaml per camera and DIR/rig_report.json.
#include <filesystem>
#include <iostream>

#include "calib/commands.h"
#include "calib/rig.h"
#include "calib/rig_report.h"
#include "common/camera/camera_io.h"
#include "common/util/atomic_file.h"

namespace mocap::calib {

void AddBoardFlags(po::options_description& options, std::string* board, double* square);
StatusOr<BoardSpec> MakeBoard(const std::string& size, double square_m);

namespace {

struct CameraImages {
  std::string name;
  std::vector<std::string> files;
};

StatusOr<std::vector<CameraImages>> ParseCameraFlags(const std::vector<std::string>& flags) {
  std::vector<CameraImages> out;
  for (const std::string& flag : flags) {
    const size_t eq = flag.find('=');
    if (eq == 0 || eq == std::string::npos || eq + 1 == flag.size())
      return Error{"bad --camera '" + flag + "': expected NAME=GLOB"};
    const std::string name = flag.substr(0, eq);
    if (name.find_first_of("/\\ ") != std::string::npos)
      return Error{"bad --camera name '" + name + "': no slashes or spaces"};
    for (const CameraImages& c : out)
      if (c.name == name) return Error{"--camera '" + name + "' given twice"};
    auto files = ExpandImagePatterns({flag.substr(eq + 1)});
    if (!files) return Error{"camera '" + name + "': " + files.error()};
    out.push_back({name, *files});
  }
  if (out.size() < 2) return Error{"a rig needs at least 2 --camera NAME=GLOB"};
  if (out.size() > 16) return Error{"at most 16 cameras"};
  for (const CameraImages& c : out) {
    if (c.files.size() != out[0].files.size())
      return Error{"camera '" + c.name + "' has " + std::to_string(c.files.size()) +
                   " images but camera '" + out[0].name + "' has " +
                   std::to_string(out[0].files.size()) +
                   " (images are paired in sorted order: every camera needs one per moment)"};
  }
  return out;
}

StatusOr<std::vector<RigCameraInput>> DetectAll(const std::vector<CameraImages>& cameras,
                                                const BoardSpec& board) {
  std::vector<RigCameraInput> inputs;
  for (const CameraImages& c : cameras) {
    std::cerr << "camera " << c.name << ":" << std::endl;
    auto detected = DetectBoardInFiles(c.files, board, {}, &std::cerr);
    if (!detected) return Error{"camera '" + c.name + "': " + detected.error()};
    RigCameraInput in{c.name, detected->image_size, {}};
    size_t next = 0;
    for (size_t m = 0; m < c.files.size(); ++m) {
      if (detected->found[m]) {
        in.views.push_back(detected->views[next++]);
      } else {
        in.views.push_back(std::nullopt);
      }
    }
    inputs.push_back(std::move(in));
  }
  return inputs;
}

}  // namespace

int RunRig(int argc, char** argv) {
  const std::string sub = "rig";
  std::vector<std::string> camera_flags;
  std::string board_text, out_dir, world = "board";
  double square = 0;
  bool floor = false;
  RigOptions rig_options;
  CommonFlags common;
  po::options_description options("mocap-calib rig options");
  options.add_options()
      ("camera", po::value(&camera_flags)->composing()->required()->value_name("NAME=GLOB"),
       "one per camera: its name and its images (quote the glob); 2 to 16 cameras");
  AddBoardFlags(options, &board_text, &square);
  options.add_options()
      ("output,o", po::value(&out_dir)->required()->value_name("DIR"),
       "folder for NAME.yaml per camera and rig_report.json")
      ("world", po::value(&world)->default_value(world),
       "board: the board at the first moment the first camera saw it (origin at its first inner "
       "corner, Z out of the printed face); camera0: the first camera's frame")
      ("floor", po::bool_switch(&floor),
       "that first board lies face up on the floor: Z is up (fails if a camera comes out below it)")
      ("huber", po::value(&rig_options.huber_px)->default_value(1.0),
       "robust loss scale of the bundle adjustment (px)");
  AddCommonFlags(options, &common);
  ParseCommandLineOrExit(argc, argv, 2, "mocap-calib " + sub,
                         "Usage: mocap-calib rig --board 9x6 --square S --camera left='l*.jpg' "
                         "--camera right='r*.jpg' -o DIR [--floor] [--report rig.png] [--json]",
                         options);
  auto board = MakeBoard(board_text, square);
  if (!board) return UsageError("mocap-calib " + sub, board.error());
  if (world != "board" && world != "camera0")
    return UsageError("mocap-calib " + sub, "bad --world '" + world + "': expected board or camera0");
  if (floor && world != "board") return UsageError("mocap-calib " + sub, "--floor needs --world board");
  rig_options.world = world == "board" ? RigOptions::World::kBoard : RigOptions::World::kCamera0;

  auto cameras = ParseCameraFlags(camera_flags);
  if (!cameras) return Fail(sub, cameras.error());
  auto inputs = DetectAll(*cameras, *board);
  if (!inputs) return Fail(sub, inputs.error());
  std::cerr << "bundle adjustment..." << std::endl;
  auto result = CalibrateRig(*inputs, *board, rig_options);
  if (!result) return Fail(sub, result.error());
  if (floor) {
    for (const RigCameraResult& c : result->cameras)
      if (c.camera.camera.CenterInWorld().z() <= 0)
        return Fail(sub, "with --floor camera '" + c.camera.name +
                             "' comes out below the floor; was the first board face up on the floor?");
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return Fail(sub, out_dir + ": cannot create folder: " + ec.message());
  for (const RigCameraResult& c : result->cameras) {
    Status written = WriteCameraFile((std::filesystem::path(out_dir) / (c.camera.name + ".yaml")).string(),
                                     c.camera.camera);
    if (!written) return Fail(sub, written.error());
  }
  nlohmann::json json = RigResultJson(*result);
  json["output_dir"] = out_dir;
  Status report = WriteFileAtomically((std::filesystem::path(out_dir) / "rig_report.json").string(),
                                      json.dump(2) + "\n");
  if (!report) return Fail(sub, report.error());
  if (!common.report_png.empty()) {
    const std::string worst_file = (*cameras)[result->worst_camera].files[result->worst_moment];
    Status drawn = WriteRigReportPng(common.report_png, *result, *board, worst_file);
    if (!drawn) return Fail(sub, drawn.error());
  }
  PrintSummary(common, json, "wrote " + out_dir + "\n" + RigResultText(*result));
  return 0;
}

}  // namespace mocap::calib
