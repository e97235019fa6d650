#include "client/client_command.h"

#include <iostream>
#include <string>

#include "client/app/client_app.h"
#include "common/util/cli.h"

namespace mocap {
namespace {

constexpr const char* kUsage =
    "Usage: mocap-client --server HOST:PORT --camera-id N --calib CAM.yaml --source URI\n"
    "                    [--name NAME] [--init FILE.yaml | --auto-init] [--gui] [--fps F]\n"
    "                    [--threshold T] [--token T] [--tracked-only]\n"
    "Tracks the markers seen by one camera and streams them to mocap-server.\n"
    "Sources: v4l2:/dev/videoN[?width=W&height=H&fps=F], video:FILE, images:PATTERN,\n"
    "         synth:TAKE.c3d|TAKE.trc[?marker_mm=25&noise=0.2&dropout=0.1&seed=1]";

// "host:port" -> (host, port); false when malformed.
bool ParseHostPort(const std::string& text, std::string* host, uint16_t* port) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) return false;
  try {
    size_t used = 0;
    const int value = std::stoi(text.substr(colon + 1), &used);
    if (used != text.size() - colon - 1 || value < 1 || value > 65535) return false;
    *host = text.substr(0, colon);
    *port = static_cast<uint16_t>(value);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

int RunClientCommand(int argc, char** argv) {
  po::options_description options("mocap-client options");
  options.add_options()("server", po::value<std::string>()->default_value("127.0.0.1:7878"),
                        "server HOST:PORT")("camera-id", po::value<uint32_t>()->default_value(0),
                                            "camera number N")(
      "calib", po::value<std::string>()->required(), "camera calibration CAM.yaml")(
      "source", po::value<std::string>()->required(), "frame source URI")(
      "name", po::value<std::string>(), "camera name (default: the calibration file's stem)")(
      "init", po::value<std::string>(), "marker init file: markers: [{name: X, x: px, y: px}]")(
      "auto-init", po::bool_switch(), "track every blob, unlabelled (labels from the server)")(
      "gui", po::bool_switch(), "initialization window (needs a display)")(
      "fps", po::value<double>()->default_value(0), "pace file/synthetic sources (0: flat out)")(
      "threshold", po::value<int>(), "fixed grey threshold 0..254 (default: automatic)")(
      "token", po::value<std::string>()->default_value(""), "server access token")(
      "tracked-only", po::bool_switch(),
      "send only the tracked markers, not the blobs no marker claims (default: all blobs)")(
      "marker-set-wait", po::value<double>()->default_value(10),
      "seconds to wait for the server's marker set before streaming");
  const auto vm = ParseCommandLineOrExit(argc, argv, 1, "mocap-client", kUsage, options);
  ClientOptions o;
  if (!ParseHostPort(vm["server"].as<std::string>(), &o.server_host, &o.server_port)) {
    return UsageError("mocap-client", "--server: expected HOST:PORT, got '" +
                                          vm["server"].as<std::string>() + "' (try --help)");
  }
  o.camera_id = vm["camera-id"].as<uint32_t>();
  o.calib_path = vm["calib"].as<std::string>();
  o.source_uri = vm["source"].as<std::string>();
  if (vm.count("name")) o.name = vm["name"].as<std::string>();
  if (vm.count("init")) o.init_path = vm["init"].as<std::string>();
  o.auto_init = vm["auto-init"].as<bool>();
  o.gui = vm["gui"].as<bool>();
  o.fps = vm["fps"].as<double>();
  o.token = vm["token"].as<std::string>();
  o.send_unlabeled = !vm["tracked-only"].as<bool>();
  o.marker_set_wait_s = vm["marker-set-wait"].as<double>();
  if (vm.count("threshold")) {
    o.threshold = vm["threshold"].as<int>();
    if (o.threshold < 0 || o.threshold > 254) {
      return UsageError("mocap-client", "--threshold: expected 0..254 (try --help)");
    }
  }
  if (!o.init_path.empty() && o.auto_init) {
    return UsageError("mocap-client", "--init and --auto-init exclude each other (try --help)");
  }
  if (!(o.fps >= 0) || !(o.marker_set_wait_s >= 0)) {
    return UsageError("mocap-client", "--fps and --marker-set-wait must be >= 0 (try --help)");
  }
  return RunClient(o);
}

}  // namespace mocap
