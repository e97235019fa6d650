#include "studio/studio_command.h"

#include <fstream>
#include <iostream>

#include "common/formats/take_reader.h"
#include "common/markers/marker_set.h"
#include "common/synth/synthetic_view.h"
#include "common/util/atomic_file.h"
#include "common/util/cli.h"
#include "studio/marker_pose.h"
#include "studio/report.h"

namespace mocap {
namespace {

constexpr const char* kUsage =
    "Usage: mocap-studio SUBCOMMAND [options]\n"
    "  take-info --take FILE.c3d|FILE.trc [--look-at-height M]\n"
    "      frames, markers, rate, units and the take's centre in world metres (Z up);\n"
    "      prints a line look_at=X,Y,Z for mocap-calib synth-rig --look-at\n"
    "  evaluate --truth TAKE --result take.trc --rig DIR [--noise PX] [--dropout P]\n"
    "      [--marker-mm MM] [--seed-base N] [--frames N] [--stats server_stats.json] [--wall-s S]\n"
    "      [--json report.json] [--lost-csv lost.csv] [--max-rms-mm X] [--max-lost-fraction F]\n"
    "      compares a reconstructed take with the ground truth it was rendered from\n"
    "  pose --take FILE.c3d|FILE.trc --markers SET.yaml --frame N -o OUT.yaml\n"
    "      writes the marker set with the pose of the take's frame N (0-based, -1: the last)";

int TakeInfo(int argc, char** argv) {
  po::options_description options("mocap-studio take-info options");
  options.add_options()("take", po::value<std::string>()->required(), "recorded take")(
      "look-at-height", po::value<double>()->default_value(1.0), "height of the look-at point (m)");
  const auto vm = ParseCommandLineOrExit(argc, argv, 2, "mocap-studio take-info", kUsage, options);
  const auto take = ReadTakeFile(vm["take"].as<std::string>());
  if (!take) {
    std::cerr << "mocap-studio take-info: " << take.error() << std::endl;
    return 1;
  }
  const MarkerTake world = TakeToWorldMetres(*take);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& frame : world.positions)
    for (const Eigen::Vector3d& p : frame)
      if (p.allFinite()) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  if (!lo.allFinite()) {
    std::cerr << "mocap-studio take-info: " << vm["take"].as<std::string>()
              << ": no visible marker in any frame" << std::endl;
    return 1;
  }
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  std::cout << "frames=" << take->frame_count() << "\nmarkers=" << take->marker_count()
            << "\nrate_hz=" << take->frame_rate_hz << "\nunits=" << LengthUnitName(take->units)
            << "\nextent_m=" << (hi - lo).x() << "," << (hi - lo).y() << "," << (hi - lo).z()
            << "\nlook_at=" << centre.x() << "," << centre.y() << ","
            << vm["look-at-height"].as<double>() << std::endl;
  return 0;
}

nlohmann::json ReadJsonOrNull(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "mocap-studio evaluate: " << path << ": not JSON (" << e.what() << ")\n";
    return nullptr;
  }
}

int Evaluate(int argc, char** argv) {
  po::options_description options("mocap-studio evaluate options");
  // clang-format off
  options.add_options()
      ("truth", po::value<std::string>()->required(), "the take the cameras rendered")
      ("result", po::value<std::string>()->required(), "the reconstructed take (TRC/C3D)")
      ("rig", po::value<std::string>()->required(), "folder of the cameras' YAML files")
      ("noise", po::value<double>()->default_value(0), "rendered centre noise (px)")
      ("dropout", po::value<double>()->default_value(0), "rendered dropout probability")
      ("marker-mm", po::value<double>()->default_value(25), "marker diameter (mm)")
      ("seed-base", po::value<uint64_t>()->default_value(1), "seed of camera 0 (k: base + k)")
      ("frames", po::value<int>(), "compare only the take's first N frames (the slice played)")
      ("stats", po::value<std::string>(), "the server's --stats JSON")
      ("wall-s", po::value<double>()->default_value(0), "wall time of the run (s)")
      ("json", po::value<std::string>(), "write the report as JSON here")
      ("lost-csv", po::value<std::string>(), "list the lost samples here (CSV)")
      ("max-rms-mm", po::value<double>(), "fail (exit 1) above this RMS error")
      ("max-lost-fraction", po::value<double>()->default_value(0.05),
       "fail (exit 1) when more observable samples than this fraction are lost");
  // clang-format on
  const auto vm = ParseCommandLineOrExit(argc, argv, 2, "mocap-studio evaluate", kUsage, options);
  const char* program = "mocap-studio evaluate";
  auto truth = ReadTakeFile(vm["truth"].as<std::string>());
  if (!truth) return std::cerr << program << ": " << truth.error() << std::endl, 1;
  if (vm.count("frames") && vm["frames"].as<int>() < truth->frame_count())
    truth->positions.resize(std::max(0, vm["frames"].as<int>()));
  auto result = ReadTakeFile(vm["result"].as<std::string>());
  if (!result) return std::cerr << program << ": " << result.error() << std::endl, 1;
  result->up_axis = UpAxis::kZ;  // our exports are in the world frame, Z up
  const auto rig = ReadRig(vm["rig"].as<std::string>());
  if (!rig) return std::cerr << program << ": " << rig.error() << std::endl, 1;

  studio::EvaluationOptions eval_options;
  eval_options.view.marker_diameter_m = vm["marker-mm"].as<double>() / 1000;
  eval_options.view.noise_px = vm["noise"].as<double>();
  eval_options.view.dropout = vm["dropout"].as<double>();
  eval_options.seed_base = vm["seed-base"].as<uint64_t>();
  const studio::Evaluation ev = studio::EvaluateTake(*truth, *result, *rig, eval_options);

  studio::RunFigures run;
  if (vm.count("stats")) run.server_stats = ReadJsonOrNull(vm["stats"].as<std::string>());
  run.wall_time_s = vm["wall-s"].as<double>();
  run.cameras = static_cast<int>(rig->size());
  run.take_path = vm["truth"].as<std::string>();
  const nlohmann::json report = studio::ReportJson(ev, eval_options, run);
  std::cout << studio::ReportTable(report);
  if (vm.count("json")) {
    const Status written = WriteFileAtomically(vm["json"].as<std::string>(), report.dump(2) + "\n");
    if (!written) return std::cerr << program << ": " << written.error() << std::endl, 1;
  }
  if (vm.count("lost-csv")) {
    std::vector<std::string> camera_names;
    for (const NamedCamera& nc : *rig) camera_names.push_back(nc.name);
    const Status written = WriteFileAtomically(vm["lost-csv"].as<std::string>(),
                                               studio::LostSamplesCsv(ev, camera_names));
    if (!written) return std::cerr << program << ": " << written.error() << std::endl, 1;
  }
  int exit_code = 0;
  if (vm.count("max-rms-mm") && !(ev.rms_mm <= vm["max-rms-mm"].as<double>())) {
    std::cerr << program << ": RMS error " << ev.rms_mm << " mm exceeds the bound "
              << vm["max-rms-mm"].as<double>() << " mm" << std::endl;
    exit_code = 1;
  }
  const double lost_fraction = ev.observable > 0 ? double(ev.lost) / ev.observable : 1.0;
  if (lost_fraction > vm["max-lost-fraction"].as<double>()) {
    std::cerr << program << ": " << ev.lost << " of " << ev.observable
              << " observable marker samples lost (bound " << vm["max-lost-fraction"].as<double>()
              << ")" << std::endl;
    exit_code = 1;
  }
  return exit_code;
}

int Pose(int argc, char** argv) {
  po::options_description options("mocap-studio pose options");
  // clang-format off
  options.add_options()
      ("take", po::value<std::string>()->required(), "a labelled take (C3D/TRC)")
      ("markers", po::value<std::string>()->required(), "the marker set (YAML)")
      ("frame", po::value<int>()->required(), "the frame of the pose (0-based, -1: the last)")
      ("output,o", po::value<std::string>()->required(), "the marker set with its pose (YAML)");
  // clang-format on
  const auto vm = ParseCommandLineOrExit(argc, argv, 2, "mocap-studio pose", kUsage, options);
  const char* program = "mocap-studio pose";
  const auto take = ReadTakeFile(vm["take"].as<std::string>());
  if (!take) return std::cerr << program << ": " << take.error() << std::endl, 1;
  const auto set = ReadMarkerSetFile(vm["markers"].as<std::string>());
  if (!set) return std::cerr << program << ": " << set.error() << std::endl, 1;
  const auto posed =
      studio::WithPoseFromTake(*set, TakeToWorldMetres(*take), vm["frame"].as<int>());
  if (!posed)
    return std::cerr << program << ": " << vm["take"].as<std::string>() << ": " << posed.error()
                     << std::endl,
           1;
  const Status written = WriteMarkerSetFile(vm["output"].as<std::string>(), *posed);
  if (!written) return std::cerr << program << ": " << written.error() << std::endl, 1;
  std::cout << program << ": " << posed->PosedCount() << " of " << posed->size()
            << " markers posed, written to " << vm["output"].as<std::string>() << std::endl;
  return 0;
}

}  // namespace

int RunStudioCommand(int argc, char** argv) {
  const std::string sub = argc > 1 ? argv[1] : "";
  if (sub == "take-info") return TakeInfo(argc, argv);
  if (sub == "evaluate") return Evaluate(argc, argv);
  if (sub == "pose") return Pose(argc, argv);
  if (sub == "--help" || sub == "-h") {
    std::cout << kUsage << std::endl;
    return 0;
  }
  return UsageError("mocap-studio", sub.empty() ? "missing sub-command (try --help)"
                                                : "unknown sub-command '" + sub + "' (try --help)");
}

}  // namespace mocap
