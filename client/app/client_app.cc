#include "client/app/client_app.h"

#include <atomic>
#include <csignal>
#include <iostream>
#include <thread>

#include "client/app/init_file.h"
#include "client/app/label_audit.h"
#include "client/gui/init_window.h"
#include "client/tracking/threshold.h"
#include "common/camera/camera_io.h"

namespace mocap {
namespace {

using Clock = std::chrono::steady_clock;
std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop = true; }

int Fail(const std::string& message) {
  std::cerr << "mocap-client: " << message << std::endl;
  return 1;
}

}  // namespace

bool StopRequested() { return g_stop; }

bool ReadNextFrame(ClientContext* context, Frame* frame) {
  while (!g_stop) {
    std::string error;
    const ReadResult result = context->source->Read(frame, &error);
    if (result == ReadResult::kFrame) return true;
    if (result == ReadResult::kEnd) return false;
    std::cerr << "mocap-client " << context->name << ": " << error << "; retrying" << std::endl;
    while (!g_stop) {
      std::this_thread::sleep_for(std::chrono::seconds(1));
      const Status reopened = context->source->Reopen();
      if (reopened.ok()) break;
      std::cerr << "mocap-client " << context->name << ": " << reopened.error() << std::endl;
    }
  }
  return false;
}

namespace {

// Headless initialization on the first frame. Returns an error message when impossible.
Status InitializeHeadless(ClientContext* context, const cv::Mat& first) {
  const ClientOptions& options = context->options;
  if (!options.init_path.empty()) {
    auto positions = ReadInitFile(options.init_path);
    if (!positions.ok()) return Error{positions.error()};
    context->tracker.Initialize(first, *positions);
  } else if (options.auto_init) {
    context->tracker.InitializeFromAllBlobs(first);
  } else if (const auto truth = context->source->TrueInitialMarkers()) {
    std::vector<MarkerTracker::NamedPosition> positions;
    for (const NamedPixel& p : *truth) positions.push_back({p.name, p.pixel});
    constexpr double kExactPositionRadiusPx = 3;  // the truth's projections are exact
    context->tracker.Initialize(first, positions, kExactPositionRadiusPx);
  } else {
    return Error{context->source->Describe() +
                 ": no initialization: give --init FILE.yaml, --auto-init or --gui"};
  }
  const std::string line = StatusLine(context->name, 0, context->tracker.markers(), {});
  std::cerr << "mocap-client " << context->name << ": initialized "
            << context->tracker.markers().size() << " markers at threshold "
            << int(context->tracker.threshold()) << ": "
            << line.substr(line.find("markers "), line.find(" | frames") - line.find("markers "))
            << std::endl;
  return OkStatus();
}

int RunHeadless(ClientContext* context, Frame frame) {
  const Status init = InitializeHeadless(context, frame.image);
  if (!init.ok()) return Fail(init.error());
  Streaming streaming(context);
  streaming.Start(OfferedMarkerSet(*context), /*wait=*/!context->options.auto_init);
  const bool paced = context->options.fps > 0 && context->options.source_uri.rfind("v4l2:", 0) != 0;
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(paced ? 1.0 / context->options.fps : 0));
  const Clock::time_point start = Clock::now();
  uint64_t processed = 0;
  std::optional<LabelAudit> audit;  // synthetic sources: the sure labels against the truth
  if (!context->options.auto_init && !context->source->MarkerNames().empty())
    audit.emplace(context->source->MarkerNames());
  do {
    if (processed > 0) context->tracker.Track(frame.image);
    if (audit) audit->Add(context->tracker.markers(), context->source->TruePixels());
    streaming.Send(frame);
    ++processed;
    streaming.Tick(Clock::now());
    if (paced) std::this_thread::sleep_until(start + period * processed);
  } while (!g_stop && ReadNextFrame(context, &frame));
  std::cerr << "mocap-client " << context->name << ": " << (g_stop ? "stopped" : "end of source")
            << " after " << processed << " frames" << std::endl;
  if (audit) {
    std::cerr << "mocap-client " << context->name << ": label audit " << audit->Summary()
              << std::endl;
  }
  return streaming.Finish() ? 0 : 1;
}

}  // namespace

Streaming::Streaming(ClientContext* context) : context_(context), stats_(Clock::now()) {}

void Streaming::Start(const std::optional<MarkerSet>& offered, bool wait) {
  if (link_) return;
  ServerLinkOptions link_options;
  link_options.host = context_->options.server_host;
  link_options.port = context_->options.server_port;
  link_options.client_name = context_->name;
  link_options.camera_id = context_->options.camera_id;
  link_options.access_token = context_->options.token;
  link_options.calibration = context_->camera;
  link_options.offered_marker_set = offered;
  link_ = std::make_unique<ServerLink>(link_options);
  link_->Start();
  if (!wait) return;
  std::cerr << "mocap-client " << context_->name << ": waiting for the server's marker set (up to "
            << context_->options.marker_set_wait_s << " s)" << std::endl;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(context_->options.marker_set_wait_s));
  while (!g_stop && Clock::now() < deadline && !link_->ServerMarkerSet()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!link_->ServerMarkerSet()) {
    const ServerLinkStats stats = link_->Stats();
    std::cerr << "mocap-client " << context_->name << ": no marker set from the server yet (server "
              << LinkStateName(stats.state)
              << (stats.last_error.empty() ? "" : ": " + stats.last_error)
              << "); sending unlabelled points until it arrives" << std::endl;
  }
}

void Streaming::RefreshMap() {
  if (!server_set_) {
    server_set_ = link_->ServerMarkerSet();
    if (server_set_) map_valid_ = false;
  }
  if (map_valid_) return;
  server_index_ =
      MapNamesToServerIndices(context_->tracker.markers(), server_set_ ? &*server_set_ : nullptr);
  map_valid_ = server_set_.has_value();
}

void Streaming::Send(const Frame& frame) {
  if (!link_) return;
  RefreshMap();
  const MarkerTracker& tracker = context_->tracker;
  const bool unlabeled = context_->options.send_unlabeled || context_->options.auto_init;
  protocol::Frame2D frame_2d =
      MakeFrame2D(context_->options.camera_id, frame, tracker.markers(), server_index_,
                  unlabeled ? &tracker.unclaimed_blobs() : nullptr,
                  unlabeled ? &tracker.merged_blobs() : nullptr,
                  /*naming_frame=*/frames_queued_ == 0 && tracker.just_initialized());
  context_->source->InjectFaults(&frame_2d);  // a test path: synth:...&wrong=P only
  link_->SendFrame(std::move(frame_2d));
  ++frames_queued_;
}

void Streaming::Tick(Clock::time_point now) {
  stats_.CountFrame();
  const ServerLinkStats link = link_ ? link_->Stats() : ServerLinkStats{};
  const std::string line =
      stats_.MaybeStatusLine(context_->name, now, context_->tracker.markers(), link);
  if (!line.empty()) std::cerr << "mocap-client " << line << std::endl;
}

bool Streaming::Finish() {
  if (!link_) return true;
  const bool done = link_->FinishStream(frames_queued_, std::chrono::seconds(5));
  const ServerLinkStats stats = link_->Stats();
  if (!done) {
    std::cerr << "mocap-client " << context_->name << ": could not deliver the end of stream to "
              << context_->options.server_host << ":" << context_->options.server_port << " ("
              << LinkStateName(stats.state)
              << (stats.last_error.empty() ? "" : ": " + stats.last_error) << ")" << std::endl;
  }
  std::cerr << "mocap-client " << context_->name << ": " << stats.frames_sent << " frames sent, "
            << stats.frames_dropped << " dropped" << std::endl;
  const std::string faults = context_->source->FaultSummary();
  if (!faults.empty()) {
    std::cerr << "mocap-client " << context_->name << ": fault injection " << faults << std::endl;
  }
  return done;
}

std::optional<MarkerSet> OfferedMarkerSet(const ClientContext& context) {
  MarkerSet set;
  set.names = context.source->MarkerNames();
  if (set.names.empty()) {
    for (const auto& m : context.tracker.markers()) {
      if (!m.name.empty()) set.names.push_back(m.name);
    }
  }
  if (set.names.empty()) return std::nullopt;
  const Status valid = ValidateMarkerSet(set, context.name + " marker names");
  if (!valid.ok()) {
    std::cerr << "mocap-client: not offering a marker set: " << valid.error() << std::endl;
    return std::nullopt;
  }
  return set;
}

int RunClient(const ClientOptions& options) {
  ClientContext context;
  context.options = options;
  context.name = options.name.empty() ? CameraNameFromPath(options.calib_path) : options.name;
  auto camera = ReadCameraFile(options.calib_path);
  if (!camera.ok()) return Fail(camera.error());
  context.camera = *camera;
  auto source = OpenFrameSource(options.source_uri, context.camera);
  if (!source.ok()) return Fail(source.error());
  context.source = std::move(*source);
  if (context.source->width() != context.camera.image_width ||
      context.source->height() != context.camera.image_height) {
    std::cerr << "mocap-client " << context.name << ": warning: " << context.source->Describe()
              << " gives " << context.source->width() << "x" << context.source->height()
              << " frames, " << options.calib_path << " is calibrated for "
              << context.camera.image_width << "x" << context.camera.image_height << std::endl;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  Frame first;
  if (!ReadNextFrame(&context, &first)) return Fail(context.source->Describe() + ": no frame");
  TrackerOptions tracker_options;
  tracker_options.detect_every_frame = options.send_unlabeled || options.auto_init;
  const uint8_t threshold =
      options.threshold >= 0 ? static_cast<uint8_t>(options.threshold) : AutoThreshold(first.image);
  context.tracker = MarkerTracker(tracker_options, threshold);
  if (options.gui) return RunInitWindow(&context, std::move(first));
  return RunHeadless(&context, std::move(first));
}

}  // namespace mocap
