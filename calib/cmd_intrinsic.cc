// `mocap-calib intrinsic --images GLOB --board 9x6 --square 0.025 -o cam.yaml`.
#include <iostream>

#include "calib/commands.h"
#include "calib/intrinsic.h"
#include "calib/intrinsic_report.h"
#include "calib/views.h"
#include "common/camera/camera_io.h"

namespace mocap::calib {

void AddBoardFlags(po::options_description& options, std::string* board, double* square) {
  options.add_options()
      ("board", po::value(board)->default_value("9x6")->value_name("COLSxROWS"),
       "inner corners of the chessboard (columns x rows)")
      ("square", po::value(square)->required()->value_name("METRES"), "side of a square (m)");
}

StatusOr<BoardSpec> MakeBoard(const std::string& size, double square_m) {
  auto parsed = ParseBoardSize(size);
  if (!parsed) return Error{parsed.error()};
  if (!(square_m > 0) || square_m > 10) return Error{"bad --square: must be in (0, 10] metres"};
  return BoardSpec{parsed->width, parsed->height, square_m};
}

StatusOr<CornerDetector> ParseDetector(const std::string& name) {
  if (name == "classic") return CornerDetector::kClassic;
  if (name == "sb") return CornerDetector::kSectorBased;
  return Error{"bad --detector '" + name + "': expected classic or sb"};
}

int RunIntrinsic(int argc, char** argv) {
  const std::string sub = "intrinsic";
  std::vector<std::string> patterns;
  std::string board_text, output, detector = "classic";
  double square = 0;
  IntrinsicOptions calib_options;
  CommonFlags common;
  po::options_description options("mocap-calib intrinsic options");
  options.add_options()
      ("images", po::value(&patterns)->multitoken()->required()->value_name("GLOB"),
       "images of the board (quoted glob or a list of files)");
  AddBoardFlags(options, &board_text, &square);
  options.add_options()
      ("output,o", po::value(&output)->required()->value_name("cam.yaml"), "camera file to write")
      ("min-views", po::value(&calib_options.min_views)->default_value(3),
       "fewest usable views accepted")
      ("detector", po::value(&detector)->default_value(detector),
       "corner detector: classic (findChessboardCorners + cornerSubPix) or sb "
       "(findChessboardCornersSB)");
  AddCommonFlags(options, &common);
  ParseCommandLineOrExit(argc, argv, 2, "mocap-calib " + sub,
                         "Usage: mocap-calib intrinsic --images 'left*.jpg' --board 9x6 "
                         "--square 0.025 -o cam.yaml [--report report.png] [--json]",
                         options);
  auto board = MakeBoard(board_text, square);
  if (!board) return UsageError("mocap-calib " + sub, board.error());
  auto det = ParseDetector(detector);
  if (!det) return UsageError("mocap-calib " + sub, det.error());
  DetectionOptions detection;
  detection.detector = *det;

  auto files = ExpandImagePatterns(patterns);
  if (!files) return Fail(sub, files.error());
  auto detected = DetectBoardInFiles(*files, *board, detection, &std::cerr);
  if (!detected) return Fail(sub, detected.error());
  if (detected->views.empty())
    return Fail(sub, "the " + board_text + " board was not found in any of the " +
                         std::to_string(files->size()) + " images (first: " + files->front() +
                         "); check --board (inner corners, columns x rows)");
  auto result = CalibrateIntrinsics(detected->views, *board, detected->image_size, calib_options);
  if (!result) return Fail(sub, result.error());
  Status written = WriteCameraFile(output, result->camera);
  if (!written) return Fail(sub, written.error());
  if (!common.report_png.empty()) {
    Status drawn = WriteIntrinsicReportPng(common.report_png, *result, output);
    if (!drawn) return Fail(sub, drawn.error());
  }
  nlohmann::json json = IntrinsicSummaryJson(*result, detected->skipped);
  json["output"] = output;
  PrintSummary(common, json,
               "wrote " + output + "\n" +
                   IntrinsicSummaryText(*result, files->size(), detected->skipped));
  return 0;
}

}  // namespace mocap::calib
