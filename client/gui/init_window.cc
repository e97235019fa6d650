#include "client/gui/init_window.h"

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "client/tracking/blob_detector.h"

namespace mocap {
namespace {

constexpr int kEsc = 27, kEnter = 13, kLineFeed = 10, kBackspace = 8, kTab = 9;

const char* const kHelp[] = {
    "drag: marquee around a marker, then type its name",
    "  Tab: next known name   Enter: confirm   Esc: cancel",
    "right-click: remove the nearest marker",
    "1: initialize   2: start streaming   3: stop streaming",
    "H: this help    Esc: quit",
};

struct UiState {
  std::vector<MarkerTracker::NamedPosition> named;  // markers the user has named
  bool dragging = false;
  cv::Point drag_start, drag_end;
  bool naming = false;
  Eigen::Vector2d naming_pixel{0, 0};
  std::string name_text;
  int name_choice = -1;
  bool help = true;
  bool initialized = false;
  bool streaming = false;
  bool marquee_done = false;
  bool remove_requested = false;
  cv::Point remove_at;
  std::string message;
};

void OnMouse(int event, int x, int y, int, void* data) {
  auto* ui = static_cast<UiState*>(data);
  if (event == cv::EVENT_LBUTTONDOWN && !ui->naming) {
    ui->dragging = true;
    ui->drag_start = ui->drag_end = {x, y};
  } else if (event == cv::EVENT_MOUSEMOVE && ui->dragging) {
    ui->drag_end = {x, y};
  } else if (event == cv::EVENT_LBUTTONUP && ui->dragging) {
    ui->dragging = false;
    ui->drag_end = {x, y};
    ui->marquee_done = true;
  } else if (event == cv::EVENT_RBUTTONDOWN) {
    ui->remove_requested = true;
    ui->remove_at = {x, y};
  }
}

// The largest blob whose centroid lies in `box`.
std::optional<Eigen::Vector2d> BlobInBox(const cv::Mat& grey, uint8_t threshold, cv::Rect box) {
  BlobDetector detector;
  std::optional<Eigen::Vector2d> best;
  int best_area = 0;
  for (const Blob& blob : detector.Detect(grey, threshold)) {
    const cv::Point c(int(std::lround(blob.centroid_px.x())),
                      int(std::lround(blob.centroid_px.y())));
    if (box.contains(c) && blob.area_px > best_area) {
      best = blob.centroid_px;
      best_area = blob.area_px;
    }
  }
  return best;
}

std::vector<std::string> KnownNames(const ClientContext& context) {
  std::vector<std::string> names = context.source->MarkerNames();
  return names;
}

void HandleMouse(ClientContext* context, const cv::Mat& grey, UiState* ui) {
  if (ui->marquee_done) {
    ui->marquee_done = false;
    const cv::Rect box =
        cv::Rect(ui->drag_start, ui->drag_end) | cv::Rect(ui->drag_end, cv::Size(1, 1));
    const auto pixel = BlobInBox(grey, context->tracker.threshold(), box);
    if (!pixel) {
      ui->message = "no blob in the marquee";
    } else {
      ui->naming = true;
      ui->naming_pixel = *pixel;
      ui->name_text.clear();
      ui->name_choice = -1;
    }
  }
  if (ui->remove_requested) {
    ui->remove_requested = false;
    const Eigen::Vector2d at(ui->remove_at.x, ui->remove_at.y);
    auto& named = ui->named;
    if (named.empty()) return;
    auto nearest = std::min_element(named.begin(), named.end(), [&](const auto& a, const auto& b) {
      return (a.pixel - at).norm() < (b.pixel - at).norm();
    });
    ui->message = "removed " + nearest->name + " (press 1 to re-initialize)";
    named.erase(nearest);
  }
}

void HandleNamingKey(const ClientContext& context, int key, UiState* ui) {
  const std::vector<std::string> names = KnownNames(context);
  if (key == kEsc) {
    ui->naming = false;
  } else if (key == kEnter || key == kLineFeed) {
    const bool taken = std::any_of(ui->named.begin(), ui->named.end(),
                                   [&](const auto& m) { return m.name == ui->name_text; });
    if (ui->name_text.empty() || taken) {
      ui->message = ui->name_text.empty() ? "type a name" : "name already used: " + ui->name_text;
      return;
    }
    ui->named.push_back({ui->name_text, ui->naming_pixel});
    ui->message = "named " + ui->name_text + " (press 1 to initialize)";
    ui->naming = false;
  } else if (key == kBackspace && !ui->name_text.empty()) {
    ui->name_text.pop_back();
  } else if (key == kTab && !names.empty()) {
    ui->name_choice = (ui->name_choice + 1) % static_cast<int>(names.size());
    ui->name_text = names[ui->name_choice];
  } else if (key >= 32 && key < 127 && ui->name_text.size() < size_t(kMaxMarkerNameLength)) {
    ui->name_text.push_back(static_cast<char>(key));
  }
}

void UpdateNamedPositions(const MarkerTracker& tracker, UiState* ui) {
  for (auto& named : ui->named) {
    for (const auto& m : tracker.markers()) {
      if (m.name == named.name && m.state == TrackState::kTracked) named.pixel = m.position_px;
    }
  }
}

// Returns false to quit.
bool HandleKey(ClientContext* context, const cv::Mat& grey, int key, Streaming* streaming,
               UiState* ui) {
  if (ui->naming) {
    HandleNamingKey(*context, key, ui);
    return true;
  }
  switch (key) {
    case kEsc:
      return false;
    case 'h':
    case 'H':
      ui->help = !ui->help;
      break;
    case '1':
      context->tracker.Initialize(grey, ui->named);
      streaming->MarkersChanged();
      ui->initialized = true;
      ui->message = "initialized " + std::to_string(context->tracker.NumTracked()) + " of " +
                    std::to_string(ui->named.size()) + " markers";
      break;
    case '2':
      if (!ui->initialized) {
        ui->message = "press 1 to initialize first";
        break;
      }
      streaming->Start(OfferedMarkerSet(*context), /*wait=*/false);
      ui->streaming = true;
      ui->message = "streaming";
      break;
    case '3':
      ui->streaming = false;
      ui->message = "stopped";
      break;
    default:
      break;
  }
  return true;
}

void DrawOverlay(const ClientContext& context, const UiState& ui, cv::Mat* bgr) {
  const cv::Scalar green(0, 220, 0), orange(0, 150, 255), red(0, 0, 255), yellow(0, 230, 230);
  auto at = [](const Eigen::Vector2d& p) {
    return cv::Point(int(std::lround(p.x())), int(std::lround(p.y())));
  };
  if (ui.initialized) {
    for (const auto& m : context.tracker.markers()) {
      const cv::Scalar colour = m.state == TrackState::kTracked  ? green
                                : m.state == TrackState::kMerged ? orange
                                                                 : red;
      cv::circle(*bgr, at(m.position_px), 8, colour, 1);
      cv::putText(*bgr, m.name, at(m.position_px) + cv::Point(10, -6), cv::FONT_HERSHEY_PLAIN, 1,
                  colour);
    }
  } else {
    for (const auto& m : ui.named) {
      cv::circle(*bgr, at(m.pixel), 8, yellow, 1);
      cv::putText(*bgr, m.name, at(m.pixel) + cv::Point(10, -6), cv::FONT_HERSHEY_PLAIN, 1, yellow);
    }
  }
  if (ui.dragging)
    cv::rectangle(*bgr, cv::Rect(ui.drag_start, ui.drag_end), cv::Scalar(255, 255, 0), 1);
  int y = bgr->rows - 10;
  const std::string status = std::string(ui.streaming ? "STREAMING" : "not streaming") + " | " +
                             std::to_string(ui.named.size()) + " named" +
                             (ui.message.empty() ? "" : " | " + ui.message);
  cv::putText(*bgr, status, {8, y}, cv::FONT_HERSHEY_PLAIN, 1, cv::Scalar(255, 255, 255));
  if (ui.naming) {
    cv::circle(*bgr, at(ui.naming_pixel), 10, cv::Scalar(255, 255, 0), 2);
    cv::putText(*bgr, "name: " + ui.name_text + "_", {8, y - 20}, cv::FONT_HERSHEY_PLAIN, 1.2,
                cv::Scalar(255, 255, 0));
  }
  if (ui.help) {
    int line_y = 20;
    for (const char* line : kHelp) {
      cv::putText(*bgr, line, {8, line_y}, cv::FONT_HERSHEY_PLAIN, 1, cv::Scalar(200, 200, 200));
      line_y += 16;
    }
  }
}

}  // namespace

int RunInitWindow(ClientContext* context, Frame frame) {
  if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr) {
    std::cerr << "mocap-client: --gui needs a display (DISPLAY is not set); use --init FILE.yaml "
                 "or --auto-init to run headless"
              << std::endl;
    return 1;
  }
  const std::string live = "mocap-client " + context->name;
  const std::string thresholded = context->name + " thresholded";
  cv::namedWindow(live, cv::WINDOW_AUTOSIZE);
  cv::namedWindow(thresholded, cv::WINDOW_AUTOSIZE);
  UiState ui;
  cv::setMouseCallback(live, OnMouse, &ui);
  Streaming streaming(context);
  const double fps = context->options.fps > 0               ? context->options.fps
                     : context->source->frame_rate_hz() > 0 ? context->source->frame_rate_hz()
                                                            : 30;
  const int wait_ms = std::max(1, static_cast<int>(1000 / fps));
  bool have_frames = true;
  while (!StopRequested()) {
    if (ui.initialized) {
      context->tracker.Track(frame.image);
      UpdateNamedPositions(context->tracker, &ui);
      if (ui.streaming) streaming.Send(frame);
    }
    streaming.Tick(std::chrono::steady_clock::now());
    HandleMouse(context, frame.image, &ui);
    cv::Mat bgr, binary;
    cv::cvtColor(frame.image, bgr, cv::COLOR_GRAY2BGR);
    DrawOverlay(*context, ui, &bgr);
    cv::imshow(live, bgr);
    cv::threshold(frame.image, binary, context->tracker.threshold(), 255, cv::THRESH_BINARY);
    cv::imshow(thresholded, binary);
    const int key = cv::waitKey(wait_ms);
    if (key >= 0 && !HandleKey(context, frame.image, key & 0xFF, &streaming, &ui)) break;
    if (have_frames) {
      Frame next;
      have_frames = ReadNextFrame(context, &next);
      if (have_frames)
        frame = std::move(next);
      else
        ui.message = "end of source (Esc quits)";
    }
  }
  cv::destroyAllWindows();
  return streaming.Finish() ? 0 : 1;
}

}  // namespace mocap
