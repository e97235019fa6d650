// `mocap-calib live --source URI --board 9x6 --square S -o cam.yaml`: the webcam workflow.
// A highgui window shows the live image with the detected corners, the snapshot count and the
// cells of the image no snapshot has covered yet (tinted red). Space takes a snapshot (when the
// board is seen), Esc or Enter finishes and calibrates, q quits without writing.
// Without a display (no DISPLAY / WAYLAND_DISPLAY) it fails with a message before opening one.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <opencv2/calib3d.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "calib/commands.h"
#include "calib/coverage.h"
#include "calib/intrinsic.h"
#include "calib/intrinsic_report.h"
#include "common/camera/camera_io.h"

namespace mocap::calib {

void AddBoardFlags(po::options_description& options, std::string* board, double* square);
StatusOr<BoardSpec> MakeBoard(const std::string& size, double square_m);

namespace {

bool HaveDisplay() {
  const char* x = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (x != nullptr && *x != '\0') || (w != nullptr && *w != '\0');
}

// "v4l2:/dev/video0[?...]", "video:FILE", "/dev/video0", "0" or a file name.
StatusOr<cv::VideoCapture> OpenSource(const std::string& uri) {
  std::string target = uri;
  int api = cv::CAP_ANY;
  if (uri.rfind("v4l2:", 0) == 0) {
    target = uri.substr(5, uri.find('?') == std::string::npos ? std::string::npos : uri.find('?') - 5);
    api = cv::CAP_V4L2;
  } else if (uri.rfind("video:", 0) == 0) {
    target = uri.substr(6);
  }
  const bool is_index = !target.empty() && target.find_first_not_of("0123456789") == std::string::npos;
  std::error_code ec;
  if (!is_index && !std::filesystem::exists(target, ec)) return Error{uri + ": no such file or device"};
  cv::VideoCapture capture;
  try {
    if (is_index) {
      capture.open(std::atoi(target.c_str()), api);
    } else {
      capture.open(target, api);
    }
  } catch (const cv::Exception& e) {
    return Error{uri + ": cannot open: " + e.err};
  }
  if (!capture.isOpened()) return Error{uri + ": cannot open the camera or video"};
  return capture;
}

void DrawPreview(cv::Mat* frame, const std::vector<cv::Point2f>& corners, bool found,
                 const BoardSpec& board, const std::vector<BoardView>& views) {
  if (frame->channels() == 1) cv::cvtColor(*frame, *frame, cv::COLOR_GRAY2BGR);
  DrawCoverage(ComputeCoverage(views, frame->size()), frame);
  if (found) cv::drawChessboardCorners(*frame, cv::Size(board.cols, board.rows), corners, true);
  const Coverage coverage = ComputeCoverage(views, frame->size());
  const std::string text = std::to_string(views.size()) + " snapshots, " +
                           std::to_string(static_cast<int>(100 * coverage.Fraction())) +
                           "% covered  [space: snapshot, Esc/Enter: calibrate, q: quit]";
  cv::putText(*frame, text, {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 255, 255}, 1, cv::LINE_AA);
}

}  // namespace

int RunLive(int argc, char** argv) {
  const std::string sub = "live";
  std::string source, board_text, output;
  double square = 0;
  CommonFlags common;
  po::options_description options("mocap-calib live options");
  options.add_options()
      ("source", po::value(&source)->required()->value_name("URI"),
       "v4l2:/dev/videoN, a device index, video:FILE or a video file");
  AddBoardFlags(options, &board_text, &square);
  options.add_options()
      ("output,o", po::value(&output)->required()->value_name("cam.yaml"), "camera file to write");
  AddCommonFlags(options, &common);
  ParseCommandLineOrExit(argc, argv, 2, "mocap-calib " + sub,
                         "Usage: mocap-calib live --source v4l2:/dev/video0 --board 9x6 --square S "
                         "-o cam.yaml\nHold the board in front of the camera; space takes a "
                         "snapshot (about 20, covering the red cells), Esc or Enter calibrates.",
                         options);
  auto board = MakeBoard(board_text, square);
  if (!board) return UsageError("mocap-calib " + sub, board.error());
  if (!HaveDisplay())
    return Fail(sub, "needs a display for its window (DISPLAY is not set); without one, save "
                     "images and use 'mocap-calib intrinsic --images'");
  auto capture = OpenSource(source);
  if (!capture) return Fail(sub, capture.error());
  const std::string window = "mocap-calib live";
  try {
    cv::namedWindow(window, cv::WINDOW_AUTOSIZE);
  } catch (const cv::Exception& e) {
    return Fail(sub, "cannot open a window: " + e.err);
  }
  std::vector<BoardView> views;
  cv::Size image_size;
  cv::Mat frame;
  bool calibrate = false;
  while (capture->read(frame) && !frame.empty()) {
    image_size = frame.size();
    std::vector<cv::Point2f> corners;
    const bool found = cv::findChessboardCorners(frame, cv::Size(board->cols, board->rows), corners,
                                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_FAST_CHECK);
    const int key = cv::waitKey(1) & 0xff;
    if (key == ' ' && found) {
      auto detection = DetectBoard(frame, *board);
      if (detection) {
        views.push_back({"snapshot" + std::to_string(views.size() + 1), detection->corners_px,
                         detection->half_window_px});
        std::cerr << "[" << views.size() << "] snapshot: " << detection->corners_px.size()
                  << " corners" << std::endl;
      }
    } else if (key == 27 || key == 13 || key == 10) {
      calibrate = true;
      break;
    } else if (key == 'q') {
      break;
    }
    cv::Mat shown = frame.clone();
    DrawPreview(&shown, corners, found, *board, views);
    cv::imshow(window, shown);
  }
  cv::destroyAllWindows();
  if (!calibrate) return Fail(sub, "stopped before calibrating (no file written)");
  auto result = CalibrateIntrinsics(views, *board, image_size);
  if (!result) return Fail(sub, result.error());
  Status written = WriteCameraFile(output, result->camera);
  if (!written) return Fail(sub, written.error());
  if (!common.report_png.empty()) {
    Status drawn = WriteIntrinsicReportPng(common.report_png, *result, output);
    if (!drawn) return Fail(sub, drawn.error());
  }
  nlohmann::json json = IntrinsicSummaryJson(*result, {});
  json["output"] = output;
  PrintSummary(common, json, "wrote " + output + "\n" + IntrinsicSummaryText(*result, views.size(), {}));
  return 0;
}

}  // namespace mocap::calib
