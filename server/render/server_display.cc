#include "server/render/server_display.h"

#include <filesystem>
#include <iostream>

namespace mocap {

StatusOr<std::unique_ptr<ServerDisplay>> ServerDisplay::Create(DisplayOptions options,
                                                               DisplaySource source,
                                                               DisplayHooks hooks) {
  std::unique_ptr<ServerDisplay> d(
      new ServerDisplay(std::move(options), std::move(source), std::move(hooks)));
  if (!d->options_.snapshot_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(d->options_.snapshot_dir, ec);
    if (ec) return Error{"--snapshot-dir " + d->options_.snapshot_dir + ": " + ec.message()};
  }
  if (d->options_.window) {
    auto window = LiveWindow::Open(d->options_.window_width, d->options_.window_height);
    if (!window.ok()) return Error{window.error()};
    d->window_ = std::move(*window);
  }
  d->next_snapshot_group_ = static_cast<uint64_t>(std::max(0, d->options_.snapshot_every));
  return d;
}

ServerDisplay::ServerDisplay(DisplayOptions options, DisplaySource source, DisplayHooks hooks)
    : options_(std::move(options)), source_(std::move(source)), hooks_(std::move(hooks)) {}

void ServerDisplay::Log(const std::string& line) const {
  if (options_.log) {
    options_.log(line);
  } else {
    std::cerr << "mocap-server: " << line << std::endl;
  }
}

Scene ServerDisplay::BuildScene() {
  std::shared_ptr<const Frame3D> frame = source_.latest_frame();
  const auto now = std::chrono::steady_clock::now();
  if (frame && frame != last_frame_) history_.Update(*frame);
  last_frame_ = frame;
  // fps: groups the server processed per second (the renderer may skip some).
  const uint64_t groups = source_.groups_processed ? source_.groups_processed() : 0;
  const double window_s = std::chrono::duration<double>(now - fps_window_start_).count();
  if (window_s >= 1.0) {
    fps_ = static_cast<double>(groups - fps_window_groups_) / window_s;
    fps_window_groups_ = groups;
    fps_window_start_ = now;
  }
  const std::vector<NamedCamera> cameras = source_.cameras();
  if (cameras.size() != cameras_.size()) cameras_ = SceneCameras(cameras);

  Scene scene;
  const std::optional<MarkerSet> set = source_.marker_set();
  scene.markers = history_.markers();
  const int count = static_cast<int>(scene.markers.size());
  const bool named = set && set->size() >= count;
  for (int i = 0; i < count; ++i) {
    scene.marker_names.push_back(named ? set->names[i] : "M" + std::to_string(i));
  }
  if (named) scene.bones = set->bones;
  scene.cameras = cameras_;
  scene.hud.fps = fps_;
  scene.hud.markers_total = set ? set->size() : count;
  if (frame) {
    scene.hud.markers_tracked = frame->triangulated();
    scene.hud.sequence = frame->sequence;
    if (frame->available_t_ns > 0 && frame->last_view_t_ns > 0) {
      scene.hud.latency_ms = static_cast<double>(frame->available_t_ns - frame->last_view_t_ns) * 1e-6;
    }
  }
  scene.hud.recording = source_.recording_state ? source_.recording_state() : "not recording";
  scene.hud.init_mode = viewer_.init_mode;
  scene.show_names = viewer_.show_names;
  scene.show_help = viewer_.show_help;
  return scene;
}

void ServerDisplay::HandleKeys() {
  for (int key : window_->PollKeys()) {
    const ViewerCommand command = viewer_.OnKey(key, static_cast<int>(cameras_.size()));
    auto run = [&](const std::function<void()>& hook, const char* what) {
      if (hook) {
        hook();
      } else {
        Log(std::string(what) + ": not available (start the server with --out DIR)");
      }
    };
    switch (command) {
      case ViewerCommand::kToggleInitMode:
        Log(std::string("marker initialization mode ") + (viewer_.init_mode ? "on" : "off"));
        if (hooks_.set_init_mode) hooks_.set_init_mode(viewer_.init_mode);
        break;
      case ViewerCommand::kStartRecording: run(hooks_.start_recording, "start recording"); break;
      case ViewerCommand::kStopAndExport: run(hooks_.stop_and_export, "stop and export"); break;
      case ViewerCommand::kQuit:
      case ViewerCommand::kNone: break;
    }
  }
  const MouseInput mouse = window_->TakeMouse();
  if (viewer_.view.is_free()) {
    viewer_.view.orbit.Orbit(mouse.orbit_dx_px, mouse.orbit_dy_px);
    viewer_.view.orbit.Pan(mouse.pan_dx_px, mouse.pan_dy_px, window_->framebuffer_height());
    viewer_.view.orbit.Zoom(mouse.zoom_steps);
  }
}

Status ServerDisplay::Snapshot(const Scene& scene, const std::string& view,
                               const std::string& file) {
  Scene copy = scene;
  copy.show_names = options_.show_names_in_snapshots;
  copy.show_help = false;
  auto image = snapshotter_.Render(std::move(copy), view, options_.snapshot_size.width,
                                   options_.snapshot_size.height);
  if (!image.ok()) return Error{image.error()};
  Status written = WritePng((std::filesystem::path(options_.snapshot_dir) / file).string(), *image);
  if (written.ok()) ++snapshots_written_;
  return written;
}

bool ServerDisplay::Tick() {
  if (window_) HandleKeys();
  Scene scene = BuildScene();
  if (window_) {
    if (!orbit_fitted_ && last_frame_) {
      viewer_.view.orbit = FitOrbitView(scene);
      orbit_fitted_ = true;
    }
    window_->Draw(scene, viewer_.view);
  }
  if (options_.snapshot_every > 0 && last_frame_ &&
      source_.groups_processed() >= next_snapshot_group_) {
    const uint64_t every = static_cast<uint64_t>(options_.snapshot_every);
    next_snapshot_group_ = (source_.groups_processed() / every + 1) * every;
    char seq[32];
    std::snprintf(seq, sizeof(seq), "%06llu", static_cast<unsigned long long>(last_frame_->sequence));
    for (const std::string& view : options_.snapshot_views) {
      if (view != "free" && !FindViewCamera(view, scene.cameras).ok()) {
        if (warned_views_.insert(view).second) Log("snapshot view " + view + ": camera not connected yet");
        continue;
      }
      Status s = Snapshot(scene, view, view + "_" + seq + ".png");
      if (!s.ok()) Log("snapshot: " + s.error());
    }
  }
  return !(window_ && window_->ShouldClose());
}

Status ServerDisplay::Finish() {
  if (options_.snapshot_dir.empty()) return OkStatus();
  const Scene scene = BuildScene();
  if (!last_frame_) return Error{"no 3D frame to snapshot (no camera sent frames)"};
  for (const std::string& view : options_.snapshot_views) {
    Status s = Snapshot(scene, view, "final_" + view + ".png");
    if (!s.ok()) return s;
  }
  return OkStatus();
}

}  // namespace mocap
