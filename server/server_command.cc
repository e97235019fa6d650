#include "server/server_command.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <sstream>
#include <thread>

#include "common/util/atomic_file.h"
#include "common/util/cli.h"
#include "server/mocap_server.h"
#include "server/pipeline.h"
#include "server/render/server_display.h"
#include "server/export/take_export.h"
#include "server/take_recorder.h"

namespace mocap {
namespace {

std::atomic<int> g_signal{0};
extern "C" void OnSignal(int signal) { g_signal = signal; }

constexpr const char* kProgram = "mocap-server";

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

po::options_description Options() {
  po::options_description options("mocap-server options");
  options.add_options()
      ("port", po::value<int>()->default_value(7878), "TCP port to listen on (0: any free port)")
      ("bind", po::value<std::string>()->default_value("0.0.0.0"), "address to listen on")
      ("markers", po::value<std::string>(), "marker set YAML; it wins over any client's")
      ("sync", po::value<std::string>()->default_value("time"),
       "group frames by capture time (time) or by sequence number (seq)")
      ("group-timeout-ms", po::value<int>(),
       "release an incomplete group after this long (default 50 for time, 1000 for seq)")
      ("rate", po::value<double>()->default_value(0),
       "frame rate (Hz) for grouping and takes; 0: estimated from the cameras")
      ("expect-cameras", po::value<int>()->default_value(0),
       "do not release groups early until this many cameras are connected")
      ("token", po::value<std::string>()->default_value(""), "access token clients must present")
      ("out", po::value<std::string>(),
       "folder for the takes (a folder per take, docs/takes.md); unfinished takes found there "
       "are recovered at start; takes start by --record, keys 2/3 or a Control message")
      ("record", po::bool_switch(), "record one take for the whole run (needs --out)")
      ("export", po::value<std::string>()->default_value("trc,csv,c3d,bvh"),
       "formats exported into the take folder when a take stops")
      ("units", po::value<std::string>()->default_value("mm"), "export units: mm or m")
      ("filter", po::value<std::string>()->default_value("none"),
       "live output filter: none, one-euro or one-euro:MIN_CUTOFF,BETA (Hz, Hz per m/s; "
       "default 2,200); the window, snapshots and stats see it, the journal and exports stay raw")
      ("stats", po::value<std::string>(), "write the figures as JSON here at exit")
      ("headless", po::bool_switch(), "no window, no display needed (snapshots still work)")
      ("snapshot-every", po::value<int>()->default_value(0),
       "write PNG snapshots every N frame groups (needs --snapshot-dir)")
      ("snapshot-dir", po::value<std::string>(),
       "folder for PNG snapshots: <view>_<sequence>.png, and final_<view>.png at exit")
      ("view", po::value<std::string>()->default_value("free"),
       "free or a camera name; for snapshots a comma list (free,cam0); the window starts there")
      ("snapshot-size", po::value<std::string>()->default_value("1280x720"), "snapshot size WxH")
      ("exit-when-done", po::bool_switch(),
       "exit once every camera sent EndOfStream (or dropped for > 3 s)")
      ("duration", po::value<double>()->default_value(0), "exit after this many seconds (0: run)")
      ("threads", po::value<int>()->default_value(1), "network threads")
      ("max-clients", po::value<int>()->default_value(64), "clients served at once")
      ("quiet", po::bool_switch(), "no per-session log lines");
  return options;
}

// Fills `options` from the command line; returns an error message for a bad value.
std::string ReadOptions(const po::variables_map& vm, ServerOptions* options) {
  const int port = vm["port"].as<int>();
  if (port < 0 || port > 65535) return "--port " + std::to_string(port) + ": not a port";
  options->port = static_cast<uint16_t>(port);
  options->bind_address = vm["bind"].as<std::string>();
  options->access_token = vm["token"].as<std::string>();
  const std::string sync = vm["sync"].as<std::string>();
  if (sync != "time" && sync != "seq") return "--sync " + sync + ": expected time or seq";
  options->sync.mode = sync == "seq" ? SyncMode::kSequence : SyncMode::kTime;
  const int timeout_ms = vm.count("group-timeout-ms") ? vm["group-timeout-ms"].as<int>()
                         : sync == "seq"              ? 1000
                                                      : 50;
  if (timeout_ms <= 0) return "--group-timeout-ms must be positive";
  options->sync.group_timeout_ns = int64_t{timeout_ms} * 1'000'000;
  const double rate = vm["rate"].as<double>();
  if (rate < 0) return "--rate must not be negative";
  if (rate > 0) options->sync.frame_period_ns = static_cast<int64_t>(1e9 / rate);
  options->sync.expect_cameras = vm["expect-cameras"].as<int>();
  options->network_threads = vm["threads"].as<int>();
  options->max_clients = vm["max-clients"].as<int>();
  options->quiet = vm["quiet"].as<bool>();
  if (vm["record"].as<bool>() && !vm.count("out")) return "--record needs --out DIR";
  auto filter = ParseLiveFilter(vm["filter"].as<std::string>());
  if (!filter.ok()) return "--filter: " + filter.error();
  options->live_filter = *filter;
  return {};
}

// The window (unless --headless) and the snapshots (with --snapshot-dir), reading `server`.
Status MakeDisplay(const po::variables_map& vm, MocapServer* server, TakeRecorder* recorder,
                   std::unique_ptr<ServerDisplay>* display) {
  DisplayOptions options;
  options.window = !vm["headless"].as<bool>();
  options.snapshot_every = vm["snapshot-every"].as<int>();
  if (options.snapshot_every < 0) return Error{"--snapshot-every must not be negative"};
  if (vm.count("snapshot-dir")) options.snapshot_dir = vm["snapshot-dir"].as<std::string>();
  if (options.snapshot_every > 0 && options.snapshot_dir.empty()) {
    return Error{"--snapshot-every needs --snapshot-dir DIR"};
  }
  options.snapshot_views = SplitCommas(vm["view"].as<std::string>());
  if (options.snapshot_views.empty()) options.snapshot_views = {"free"};
  auto size = ParseSnapshotSize(vm["snapshot-size"].as<std::string>());
  if (!size.ok()) return Error{size.error()};
  options.snapshot_size = *size;
  if (!options.window && options.snapshot_dir.empty()) return OkStatus();
  DisplaySource source;
  source.latest_frame = [server] { return server->LatestFrame(); };
  source.marker_set = [server] { return server->marker_set(); };
  source.cameras = [server] { return server->Cameras(); };
  source.groups_processed = [server] { return server->stats().groups_processed(); };
  DisplayHooks hooks;
  if (recorder != nullptr) {
    source.recording_state = [recorder] { return recorder->recording() ? "REC" : "not recording"; };
    hooks.start_recording = [recorder] { recorder->StartTake(); };
    hooks.stop_and_export = [recorder] { recorder->StopTake(); };
  } else {
    source.recording_state = [] { return std::string("not recording (no --out)"); };
  }
  auto made = ServerDisplay::Create(options, source, hooks);
  if (!made.ok()) return Error{made.error()};
  *display = std::move(*made);
  return OkStatus();
}

}  // namespace

int RunServerCommand(int argc, char** argv) {
  const auto vm = ParseCommandLineOrExit(argc, argv, 1, kProgram, "Usage: mocap-server [options]",
                                         Options());
  ServerOptions options;
  if (const std::string error = ReadOptions(vm, &options); !error.empty()) {
    return UsageError(kProgram, error);
  }
  const auto units = ParseLengthUnit(vm["units"].as<std::string>());
  if (!units) return UsageError(kProgram, "--units " + vm["units"].as<std::string>() + ": expected mm or m");
  std::vector<std::string> exports;
  for (const std::string& format : SplitCommas(vm["export"].as<std::string>())) {
    const auto& known = ExportFormats();
    if (std::find(known.begin(), known.end(), format) == known.end()) {
      return UsageError(kProgram, "--export " + format + ": unknown format (trc, csv, c3d, bvh)");
    }
    exports.push_back(format);
  }
  if (vm.count("markers")) {
    auto set = ReadMarkerSetFile(vm["markers"].as<std::string>());
    if (!set.ok()) {
      std::cerr << kProgram << ": " << set.error() << std::endl;
      return 1;
    }
    options.marker_set = *set;
  }

  std::unique_ptr<TakeRecorder> recorder;
  if (vm.count("out")) {
    TakeRecorderOptions take_options;
    take_options.out_dir = vm["out"].as<std::string>();
    take_options.exports = exports;
    take_options.units = *units;
    take_options.sync_mode = options.sync.mode;
    take_options.configured_period_ns = options.sync.frame_period_ns;
    recorder = std::make_unique<TakeRecorder>(take_options);
    recorder->Start();
    if (vm["record"].as<bool>()) recorder->StartTake();
    options.recorder = recorder.get();
  }
  MocapServer server(options);
  std::unique_ptr<ServerDisplay> display;
  if (Status made = MakeDisplay(vm, &server, recorder.get(), &display); !made.ok()) {
    std::cerr << kProgram << ": " << made.error() << std::endl;
    return 1;
  }
  if (Status started = server.Start(); !started.ok()) {
    std::cerr << kProgram << ": " << started.error() << std::endl;
    return 1;
  }
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  // One write: the recorder may be logging its recovery from its own thread.
  std::cerr << (std::string(kProgram) + ": listening on " + options.bind_address + ":" +
                std::to_string(server.port()) + " (sync " + vm["sync"].as<std::string>() + ")\n")
            << std::flush;
  if (options.live_filter) {
    std::cerr << kProgram << ": live output is filtered: " << DescribeOneEuro(*options.live_filter)
              << "; the journal and the exports stay raw" << std::endl;
  }

  const auto start = std::chrono::steady_clock::now();
  auto next_status = start + std::chrono::seconds(1);
  const double duration_s = vm["duration"].as<double>();
  const bool exit_when_done = vm["exit-when-done"].as<bool>();
  while (g_signal == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (display && !display->Tick()) break;  // Esc or the window was closed
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_status) {
      std::cerr << kProgram << ": " << server.stats().StatusLine(SteadyNowNs()) << std::endl;
      next_status += std::chrono::seconds(1);
    }
    if (duration_s > 0 && now - start >= std::chrono::duration<double>(duration_s)) break;
    if (exit_when_done && server.AllCamerasDone()) break;
  }
  if (g_signal != 0) std::cerr << kProgram << ": signal " << g_signal << ", shutting down" << std::endl;
  server.Stop();
  if (display) {
    if (Status final_shots = display->Finish(); !final_shots.ok()) {
      std::cerr << kProgram << ": final snapshot: " << final_shots.error() << std::endl;
    } else if (display->snapshots_written() > 0) {
      std::cerr << kProgram << ": wrote " << display->snapshots_written() << " snapshots to "
                << vm["snapshot-dir"].as<std::string>() << std::endl;
    }
  }

  int status = 0;
  if (vm.count("stats")) {
    const std::string path = vm["stats"].as<std::string>();
    nlohmann::json stats = server.stats().ToJson();
    stats["frame_rate_hz"] = server.FrameRateHz();
    Status written = WriteFileAtomically(path, stats.dump(2) + "\n");
    if (!written.ok()) {
      std::cerr << kProgram << ": " << written.error() << std::endl;
      status = 1;
    }
  }
  if (recorder) recorder->Shutdown();  // stops the take in progress and exports it
  return status;
}

}  // namespace mocap
