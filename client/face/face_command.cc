#include "client/face/face_command.h"

#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>

#include "client/face/face_input.h"
#include "client/face/face_markers.h"
#include "client/face/face_take.h"
#include "client/face/face_tracker.h"
#include "client/face/face_window.h"
#include "client/face/head_compensation.h"
#include "client/face/one_euro.h"
#include "common/util/cli.h"

namespace mocap {
namespace {

constexpr const char* kProgram = "mocap-face";
constexpr const char* kUsage =
    "Usage: mocap-face --source URI --markers FILE.yaml --headless [--frames N] --out DIR\n"
    "                  [--scale S] [--fps F] [--smooth [--smooth-min-cutoff HZ] [--smooth-beta "
    "B]]\n"
    "Facial performance capture: tracks coloured face markers (CamShift on each marker's hue),\n"
    "positions relative to the first marker (the nose), x right, y up; writes DIR/take_NNN.bvh\n"
    "and DIR/take_NNN.csv. Markers named rigid_* (or with rigid: 1), three or more, enable head\n"
    "motion compensation. Sources: video:FILE, images:PATTERN, v4l2:/dev/videoN.\n"
    "Without --headless: windows Original and Trackbar; keys 1 calibration, 2 start, 3 stop and\n"
    "save, H help, Esc quit; --markers preselects; left click selects a marker (the first is the\n"
    "nose), right click removes the nearest.";

struct FaceOptions {
  std::string source, markers_path, out_dir;
  bool headless = false;
  long frames = 0;  // 0: the whole source
  double scale = 1, fps = 0;
  std::optional<OneEuroOptions> smooth;
};

bool HasDisplay() {
  return std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr;
}

int RunHeadless(const FaceOptions& o) {
  StatusOr<std::vector<FaceMarker>> markers = ReadFaceMarkersFile(o.markers_path);
  if (!markers.ok()) return std::cerr << kProgram << ": " << markers.error() << "\n", 1;
  StatusOr<std::unique_ptr<FaceInput>> input = FaceInput::Open(o.source, o.fps);
  if (!input.ok()) return std::cerr << kProgram << ": " << input.error() << "\n", 1;
  cv::Mat bgr;
  double t_s = 0;
  if (!(*input)->Read(&bgr, &t_s)) {
    std::cerr << kProgram << ": source '" << o.source << "': no frame\n";
    return 1;
  }
  FaceTracker tracker;
  if (Status s = tracker.Init(bgr, *markers); !s.ok()) {
    return std::cerr << kProgram << ": " << o.markers_path << ": " << s.error() << "\n", 1;
  }
  HeadCompensation head(*markers);
  if (head.rigid_count() > 0 && !head.Enabled()) {
    std::cerr << kProgram << ": " << head.rigid_count()
              << " rigid marker(s): head compensation needs 3 or more, it is off\n";
  }
  FaceTake take;
  for (const FaceMarker& m : *markers) take.marker_names.push_back(m.name);
  do {
    take.time_s.push_back(t_s);
    take.positions.push_back(RelativeToNose(head.Compensate(tracker.Track(bgr)), o.scale));
  } while ((o.frames == 0 || take.frame_count() < o.frames) && (*input)->Read(&bgr, &t_s));
  std::optional<FaceTake> smoothed;
  if (o.smooth) smoothed = SmoothFaceTake(take, *o.smooth);
  StatusOr<std::string> stem = SaveFaceTake(o.out_dir, take, smoothed ? &*smoothed : nullptr);
  if (!stem.ok()) return std::cerr << kProgram << ": " << stem.error() << "\n", 1;
  std::cout << kProgram << ": " << take.frame_count() << " frames -> " << *stem << ".bvh, " << *stem
            << ".csv\n";
  return 0;
}

}  // namespace

int RunFaceCommand(int argc, char** argv) {
  po::options_description options("mocap-face options");
  options.add_options()("source", po::value<std::string>()->required(), "frame source URI")(
      "markers", po::value<std::string>(), "marker file FILE.yaml (required with --headless)")(
      "headless", po::bool_switch(), "no window: track the whole source, save, exit")(
      "frames", po::value<long>()->default_value(0), "stop after N frames (0: whole source)")(
      "out", po::value<std::string>()->default_value("."), "folder of the take_NNN files")(
      "scale", po::value<double>()->default_value(1.0), "units per pixel of the positions")(
      "fps", po::value<double>()->default_value(0),
      "frame rate of image sequences (0: the source's, else 30)")(
      "smooth", po::bool_switch(), "One-Euro smoothing: BVH and take_NNN.smooth.csv (CSV raw)")(
      "smooth-min-cutoff", po::value<double>()->default_value(1.0), "One-Euro min cutoff, Hz")(
      "smooth-beta", po::value<double>()->default_value(0.05), "One-Euro speed coefficient");
  const auto vm = ParseCommandLineOrExit(argc, argv, 1, kProgram, kUsage, options);
  FaceOptions o;
  o.source = vm["source"].as<std::string>();
  o.headless = vm["headless"].as<bool>();
  o.frames = vm["frames"].as<long>();
  o.out_dir = vm["out"].as<std::string>();
  o.scale = vm["scale"].as<double>();
  o.fps = vm["fps"].as<double>();
  if (o.frames < 0) return UsageError(kProgram, "--frames: expected N >= 0 (try --help)");
  if (!(o.scale > 0)) return UsageError(kProgram, "--scale: expected S > 0 (try --help)");
  if (o.fps < 0) return UsageError(kProgram, "--fps: expected F >= 0 (try --help)");
  if (vm["smooth"].as<bool>()) {
    OneEuroOptions smooth;
    smooth.min_cutoff_hz = vm["smooth-min-cutoff"].as<double>();
    smooth.beta = vm["smooth-beta"].as<double>();
    if (!(smooth.min_cutoff_hz > 0) || !(smooth.beta >= 0)) {
      return UsageError(kProgram,
                        "--smooth-min-cutoff must be > 0, --smooth-beta >= 0 (try --help)");
    }
    o.smooth = smooth;
  }
  if (!o.headless) {
    if (!HasDisplay()) {
      std::cerr << kProgram << ": the interactive mode needs a display (DISPLAY is not set); "
                << "use --headless --markers FILE.yaml\n";
      return 1;
    }
    FaceWindowOptions w;
    w.source = o.source;
    w.out_dir = o.out_dir;
    w.scale = o.scale;
    w.fps = o.fps;
    w.frames = o.frames;
    w.smooth = o.smooth;
    if (vm.count("markers")) {
      StatusOr<std::vector<FaceMarker>> names =
          ReadFaceMarkersFile(vm["markers"].as<std::string>());
      if (!names.ok()) return std::cerr << kProgram << ": " << names.error() << "\n", 1;
      w.names = *names;
    }
    return RunFaceWindow(w);
  }
  if (!vm.count("markers")) {
    return UsageError(kProgram, "--headless needs --markers FILE.yaml (try --help)");
  }
  o.markers_path = vm["markers"].as<std::string>();
  return RunHeadless(o);
}

}  // namespace mocap
