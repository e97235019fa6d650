#include "client/face/face_window.h"

#include <iostream>
#include <memory>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "client/face/face_input.h"
#include "client/face/face_take.h"
#include "client/face/face_tracker.h"
#include "client/face/head_compensation.h"

namespace mocap {
namespace {

constexpr const char* kOriginal = "Original";
constexpr const char* kTrackbar = "Trackbar";
constexpr const char* kProgram = "mocap-face";

struct Click {
  int event = -1;
  cv::Point2f at;
};

void OnMouse(int event, int x, int y, int /*flags*/, void* user) {
  // Qt reports a second press soon after the first as a double click: a click all the same.
  if (event == cv::EVENT_LBUTTONDBLCLK) event = cv::EVENT_LBUTTONDOWN;
  if (event == cv::EVENT_RBUTTONDBLCLK) event = cv::EVENT_RBUTTONDOWN;
  if (event == cv::EVENT_LBUTTONDOWN || event == cv::EVENT_RBUTTONDOWN) {
    *static_cast<Click*>(user) = {event, cv::Point2f(static_cast<float>(x), static_cast<float>(y))};
  }
}

class FaceSession {
 public:
  explicit FaceSession(const FaceWindowOptions& options)
      : options_(options), markers_(options.names) {}

  // One frame: apply the pending click, track, record when capturing, draw.
  void Step(const cv::Mat& bgr, double t_s, Click* click) {
    tracker_.SetMask(saturation_, value_);
    if (!initialized_) InitSelection(bgr);
    if (click->event >= 0 && !capturing_) ApplyClick(bgr, *click);
    click->event = -1;
    const auto image_px =
        markers_.empty() ? std::vector<std::optional<cv::Point2f>>{} : tracker_.Track(bgr);
    for (size_t m = 0; m < image_px.size(); ++m) {
      if (image_px[m]) markers_[m].first_px = *image_px[m];  // the selection follows the face
    }
    if (capturing_) {
      if (take_.frame_count() == 0) capture_start_s_ = t_s;  // the take's first frame is at 0
      take_.time_s.push_back(t_s - capture_start_s_);
      take_.positions.push_back(RelativeToNose(head_->Compensate(image_px), options_.scale));
    }
    Draw(bgr, image_px);
  }
  // Key handling; false to quit.
  bool Key(int key, const cv::Mat& bgr) {
    if (key == 27) return Stop(), false;
    if (key == 'h' || key == 'H') help_ = !help_;
    if (key == '1') Stop();
    if (key == '2' && !capturing_ && !markers_.empty()) Start(bgr);
    if (key == '3') Stop();
    return true;
  }
  void Stop() {
    if (!capturing_) return;
    capturing_ = false;
    std::optional<FaceTake> smoothed;
    if (options_.smooth) smoothed = SmoothFaceTake(take_, *options_.smooth);
    StatusOr<std::string> stem =
        SaveFaceTake(options_.out_dir, take_, smoothed ? &*smoothed : nullptr);
    if (!stem.ok()) {
      std::cerr << kProgram << ": " << stem.error() << "\n";
      failed_ = true;
      return;
    }
    std::cout << kProgram << ": " << take_.frame_count() << " frames -> " << *stem << ".bvh"
              << std::endl;
  }
  bool failed() const { return failed_; }
  int* saturation() { return &saturation_; }
  int* value() { return &value_; }

 private:
  // The markers of --markers, selected on the first frame (dropped with a message if they
  // cannot be tracked there).
  void InitSelection(const cv::Mat& bgr) {
    initialized_ = true;
    if (markers_.empty()) return;
    if (Status s = tracker_.Init(bgr, markers_); !s.ok()) {
      std::cerr << kProgram << ": " << s.error() << "; starting with no marker\n";
      markers_.clear();
    }
  }
  void ApplyClick(const cv::Mat& bgr, const Click& click) {
    if (click.event == cv::EVENT_RBUTTONDOWN && !markers_.empty()) {
      size_t nearest = 0;
      for (size_t m = 1; m < markers_.size(); ++m) {
        if (cv::norm(markers_[m].first_px - click.at) <
            cv::norm(markers_[nearest].first_px - click.at)) {
          nearest = m;
        }
      }
      markers_.erase(markers_.begin() + static_cast<long>(nearest));
    } else if (click.event == cv::EVENT_LBUTTONDOWN &&
               static_cast<int>(markers_.size()) < kMaxFaceMarkers) {
      FaceMarker marker;
      marker.name = markers_.empty() ? "nose" : "marker_" + std::to_string(next_name_);
      ++next_name_;
      marker.first_px = click.at;
      markers_.push_back(marker);
    }
    if (Status s = tracker_.Init(bgr, markers_); !s.ok()) {
      std::cerr << kProgram << ": " << s.error() << "; marker removed\n";
      markers_.pop_back();
      if (!markers_.empty()) tracker_.Init(bgr, markers_);
    }
  }
  void Start(const cv::Mat& bgr) {
    if (Status s = tracker_.Init(bgr, markers_); !s.ok()) {
      std::cerr << kProgram << ": capture not started: " << s.error() << "\n";
      return;
    }
    take_ = FaceTake{};
    for (const FaceMarker& m : markers_) take_.marker_names.push_back(m.name);
    head_ = std::make_unique<HeadCompensation>(markers_);
    capturing_ = true;
    std::cout << kProgram << ": capture started (3 stops and saves)" << std::endl;
  }
  void Draw(const cv::Mat& bgr, const std::vector<std::optional<cv::Point2f>>& image_px) {
    cv::Mat view = bgr.clone();
    for (size_t m = 0; m < markers_.size(); ++m) {
      const cv::Scalar colour = image_px[m] ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255);
      cv::rectangle(view, tracker_.window(static_cast<int>(m)), colour, 1);
      cv::putText(view, markers_[m].name, markers_[m].first_px + cv::Point2f(8, -8),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
    }
    const std::string state =
        capturing_ ? "CAPTURE " + std::to_string(take_.frame_count()) : "CALIBRATION";
    cv::putText(view, state, {10, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 255, 255}, 2);
    if (help_) {
      int y = 45;
      for (const char* line :
           {"1 calibration  2 start capture  3 stop and save", "H help  Esc quit",
            "left click: select (first = nose)  right click: remove nearest"}) {
        cv::putText(view, line, {10, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1);
        y += 18;
      }
    }
    cv::imshow(kOriginal, view);
  }

  const FaceWindowOptions& options_;
  FaceTracker tracker_;
  std::vector<FaceMarker> markers_;
  size_t next_name_ = 1;
  std::unique_ptr<HeadCompensation> head_;
  FaceTake take_;
  bool initialized_ = false, capturing_ = false, help_ = true, failed_ = false;
  double capture_start_s_ = 0;
  int saturation_ = 60, value_ = 40;
};

}  // namespace

int RunFaceWindow(const FaceWindowOptions& options) {
  StatusOr<std::unique_ptr<FaceInput>> input = FaceInput::Open(options.source, options.fps);
  if (!input.ok()) return std::cerr << kProgram << ": " << input.error() << "\n", 1;
  FaceSession session(options);
  Click click;
  cv::namedWindow(kOriginal);
  cv::namedWindow(kTrackbar);
  cv::createTrackbar("S min", kTrackbar, nullptr, 255);
  cv::createTrackbar("V min", kTrackbar, nullptr, 255);
  cv::setTrackbarPos("S min", kTrackbar, *session.saturation());
  cv::setTrackbarPos("V min", kTrackbar, *session.value());
  cv::setMouseCallback(kOriginal, OnMouse, &click);
  cv::Mat bgr;
  double t_s = 0;
  const int wait_ms = options.source.rfind("v4l2:", 0) == 0 ? 1 : 30;
  for (long frame = 0;
       (options.frames == 0 || frame < options.frames) && (*input)->Read(&bgr, &t_s); ++frame) {
    *session.saturation() = cv::getTrackbarPos("S min", kTrackbar);
    *session.value() = cv::getTrackbarPos("V min", kTrackbar);
    session.Step(bgr, t_s, &click);
    const int key = cv::waitKey(wait_ms);
    if (key >= 0 && !session.Key(key & 0xFF, bgr)) {
      std::cout << kProgram << ": quit (Esc)\n";
      break;
    }
  }
  session.Stop();
  cv::destroyAllWindows();
  return session.failed() ? 1 : 0;
}

}  // namespace mocap
