// `mocap-calib extrinsic --camera cam.yaml --image IMG --board 9x6 --square S -o cam.yaml
// [--floor]`: the camera's pose in the world frame one board view defines (calib/extrinsic.h).
#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "calib/commands.h"
#include "calib/extrinsic.h"
#include "calib/report.h"
#include "calib/rig_summary.h"
#include "calib/views.h"
#include "common/camera/camera_io.h"

namespace mocap::calib {

void AddBoardFlags(po::options_description& options, std::string* board, double* square);
StatusOr<BoardSpec> MakeBoard(const std::string& size, double square_m);

namespace {

Status WriteExtrinsicReport(const std::string& path, const std::string& image_file,
                            const std::vector<cv::Point2f>& detected,
                            const ExtrinsicResult& result) {
  ErrorBars bars{"extrinsic: reprojection RMS of the view", {image_file}, {result.rms_px}};
  WorstView view;
  char title[256];
  std::snprintf(title, sizeof(title), "%s, %.3f px", image_file.c_str(), result.rms_px);
  view.title = title;
  view.image = cv::imread(image_file);
  view.image_size = cv::Size(result.camera.image_width, result.camera.image_height);
  view.detected_px = detected;
  view.reprojected_px = result.reprojected_px;
  return WritePanelsPng(path, {DrawErrorBars(bars, 640), DrawWorstView(view, 640)});
}

}  // namespace

int RunExtrinsic(int argc, char** argv) {
  const std::string sub = "extrinsic";
  std::string camera_file, image_file, board_text, output;
  double square = 0;
  bool floor = false;
  CommonFlags common;
  po::options_description options("mocap-calib extrinsic options");
  options.add_options()
      ("camera", po::value(&camera_file)->required()->value_name("cam.yaml"),
       "the camera's intrinsic calibration")
      ("image", po::value(&image_file)->required()->value_name("IMG"), "one view of the board");
  AddBoardFlags(options, &board_text, &square);
  options.add_options()
      ("output,o", po::value(&output)->required()->value_name("cam.yaml"), "camera file to write")
      ("floor", po::bool_switch(&floor),
       "the board lies face up on the floor: world Z is up (fails if the camera comes out "
       "below the floor)");
  AddCommonFlags(options, &common);
  ParseCommandLineOrExit(argc, argv, 2, "mocap-calib " + sub,
                         "Usage: mocap-calib extrinsic --camera cam.yaml --image IMG --board 9x6 "
                         "--square S -o cam.yaml [--floor]\n"
                         "World: origin at the first inner corner, X along the board's columns, "
                         "Y against its rows, Z out of the printed face (up with --floor).",
                         options);
  auto board = MakeBoard(board_text, square);
  if (!board) return UsageError("mocap-calib " + sub, board.error());
  auto camera = ReadCameraFile(camera_file);
  if (!camera) return Fail(sub, camera.error());
  auto detected = DetectBoardInFiles({image_file}, *board, {}, &std::cerr);
  if (!detected) return Fail(sub, detected.error());
  if (detected->views.empty())
    return Fail(sub, image_file + ": the " + board_text + " board was not found");
  if (detected->image_size != cv::Size(camera->image_width, camera->image_height))
    return Fail(sub, image_file + ": image size differs from " + camera_file);
  const std::vector<cv::Point2f>& corners = detected->views[0].corners_px;
  auto result = EstimateExtrinsic(*camera, corners, *board);
  if (!result) return Fail(sub, image_file + ": " + result.error());
  const Eigen::Vector3d centre = result->camera.CenterInWorld();
  if (floor && centre.z() <= 0)
    return Fail(sub, image_file + ": with --floor the camera comes out below the floor "
                     "(z = " + std::to_string(centre.z()) + " m); is the board face up?");
  Status written = WriteCameraFile(output, result->camera);
  if (!written) return Fail(sub, written.error());
  if (!common.report_png.empty()) {
    Status drawn = WriteExtrinsicReport(common.report_png, image_file, corners, *result);
    if (!drawn) return Fail(sub, drawn.error());
  }
  const std::vector<NamedCamera> named = {{CameraNameFromPath(output), result->camera}};
  nlohmann::json json = CameraJson(named[0]);
  json["view_rms_px"] = result->rms_px;
  json["output"] = output;
  char line[160];
  std::snprintf(line, sizeof(line), "view reprojection RMS %.3f px\n", result->rms_px);
  PrintSummary(common, json, "wrote " + output + "\n" + line + RigSummaryText(named));
  return 0;
}

}  // namespace mocap::calib
