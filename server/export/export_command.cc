#include "server/export/export_command.h"

#include <filesystem>
#include <iostream>

#include "common/formats/motion_analysis.h"
#include "common/markers/marker_set.h"
#include "common/util/cli.h"
#include "server/take/take_folder.h"

namespace mocap {
namespace {

constexpr const char* kProgram = "mocap-export";

ExportSnapshotHook& SnapshotHook() {
  static ExportSnapshotHook hook;
  return hook;
}

po::options_description Options() {
  po::options_description options("mocap-export options");
  // clang-format off
  options.add_options()
      ("take", po::value<std::string>(), "the take folder (positional)")
      ("trc", po::value<std::string>(), "write an OpenSim TRC file")
      ("c3d", po::value<std::string>(), "write a C3D file (float, Intel)")
      ("bvh", po::value<std::string>(), "write a BVH file (skeleton: --bvh-skeleton)")
      ("bvh-skeleton", po::value<std::string>()->default_value("markers"),
       "BVH skeleton: markers (a translating joint per marker) or rotational (a rotating joint "
       "per bone of the marker set)")
      ("analysis", po::value<std::string>(),
       "write the motion analysis (bone lengths, joint angles per frame) to F.csv and its "
       "statistics to F_stats.csv")
      ("one-euro", po::value<std::string>(),
       "One-Euro filter on the exported positions: MIN_CUTOFF,BETA (Hz, Hz per m/s; e.g. 2,200)")
      ("csv", po::value<std::string>(), "write a CSV file")
      ("calib", po::value<std::string>(), "re-triangulate with this rig (NAME.yaml per camera)")
      ("single-pass", po::bool_switch(),
       "label in one pass, exactly as live (default: twice, the second pass knowing from the "
       "first frame what the first learnt, then once backwards to fill the gaps it can)")
      ("forward-only", po::bool_switch(),
       "no backward pass and no gap bridge: the second forward pass's labels only")
      ("no-bridge", po::bool_switch(),
       "do not bridge short gaps from the groups' own 2D points (after the backward pass)")
      ("markers", po::value<std::string>(),
       "label again with this marker set (the take's names in its order, e.g. with a pose)")
      ("lowpass", po::value<double>()->default_value(0),
       "zero-phase 2nd-order Butterworth low-pass at HZ (0: off)")
      ("max-gap", po::value<int>(), "fill gaps up to N frames with a cubic spline (off unless given; the issue's default N is 10)")
      ("recover", po::bool_switch(), "recover unfinished takes (TAKE_DIR may be the --out folder)")
      ("units", po::value<std::string>()->default_value("mm"), "output units: mm or m")
      ("snapshot", po::value<int>(), "render this frame (0-based) to -o F.png (renderer)")
      ("view", po::value<std::string>()->default_value("free"), "snapshot view: free or CAMERA")
      (",o", po::value<std::string>(), "snapshot PNG file");
  // clang-format on
  return options;
}

int Fail(const std::string& message) {
  std::cerr << kProgram << ": " << message << std::endl;
  return 1;
}

int Recover(const std::string& dir, const ExportOptions& options, BvhSkeleton skeleton) {
  std::vector<std::string> takes;
  if (take::CheckTakeFolder(dir).ok()) {
    takes.push_back(dir);
  } else {
    takes = take::FindUnfinishedTakes(dir);
    if (take::ListTakes(dir).empty()) return Fail(take::CheckTakeFolder(dir).error());
  }
  for (const std::string& t : takes) {
    auto loaded = LoadTake(t, options);
    if (!loaded.ok()) return Fail(loaded.error());
    if (Status s = WriteTakeExports(*loaded, ExportFormats(), skeleton); !s.ok()) {
      return Fail(s.error());
    }
    if (Status s = WriteTakeState(*loaded, "recovered"); !s.ok()) return Fail(s.error());
    std::cerr << kProgram << ": recovered " << t << ": " << loaded->take.frame_count()
              << " frames; journal: " << loaded->scan.Describe() << std::endl;
  }
  if (takes.empty()) std::cerr << kProgram << ": no unfinished take in " << dir << std::endl;
  return 0;
}

}  // namespace

void RegisterExportSnapshotHook(ExportSnapshotHook hook) { SnapshotHook() = std::move(hook); }

int RunExportCommand(int argc, char** argv) {
  po::positional_options_description positional;
  positional.add("take", 1);
  const auto vm = ParseCommandLineOrExit(
      argc, argv, 1, kProgram, "Usage: mocap-export TAKE_DIR [options]", Options(), &positional);
  if (!vm.count("take")) return UsageError(kProgram, "give the take folder (TAKE_DIR)");
  const std::string dir = vm["take"].as<std::string>();
  ExportOptions options;
  const auto units = ParseLengthUnit(vm["units"].as<std::string>());
  if (!units) return UsageError(kProgram, "--units: expected mm or m");
  options.units = *units;
  if (vm.count("calib")) options.calib_dir = vm["calib"].as<std::string>();
  options.two_pass = !vm["single-pass"].as<bool>();
  options.backward_pass = !vm["forward-only"].as<bool>();
  options.bridge_gaps = !vm["no-bridge"].as<bool>();
  if (vm.count("markers")) {
    auto set = ReadMarkerSetFile(vm["markers"].as<std::string>());
    if (!set.ok()) return UsageError(kProgram, "--markers: " + set.error());
    options.marker_set = *set;
  }
  options.lowpass_hz = vm["lowpass"].as<double>();
  if (options.lowpass_hz < 0) return UsageError(kProgram, "--lowpass must not be negative");
  if (vm.count("max-gap")) {
    options.max_gap = vm["max-gap"].as<int>();
    if (options.max_gap <= 0) return UsageError(kProgram, "--max-gap must be positive");
  }
  if (vm.count("one-euro")) {
    auto one_euro = ParseOneEuroParameters(vm["one-euro"].as<std::string>());
    if (!one_euro.ok()) return UsageError(kProgram, "--one-euro: " + one_euro.error());
    options.one_euro = *one_euro;
  }
  const auto skeleton = ParseBvhSkeleton(vm["bvh-skeleton"].as<std::string>());
  if (!skeleton) return UsageError(kProgram, "--bvh-skeleton: expected markers or rotational");
  if (vm.count("snapshot") && !SnapshotHook()) {
    return UsageError(kProgram, "--snapshot: this build has no renderer");
  }
  if (vm["recover"].as<bool>()) return Recover(dir, options, *skeleton);

  std::cerr << kProgram << ": reading " << dir << std::endl;
  int shown = 0;  // long exports: a line every 10 % of the journal
  options.progress = [&shown](double fraction) {
    const int tenth = static_cast<int>(fraction * 10);
    if (tenth <= shown) return;
    shown = tenth;
    std::cerr << kProgram << ": " << tenth * 10 << "% of the labelling done" << std::endl;
  };
  auto loaded = LoadTake(dir, options);
  if (!loaded.ok()) return Fail(loaded.error());
  std::cerr << kProgram << ": " << loaded->take.frame_count() << " frames of "
            << loaded->take.marker_count() << " markers at " << loaded->take.frame_rate_hz
            << " Hz; journal: " << loaded->scan.Describe() << std::endl;
  for (const std::string& name : loaded->recalibrated) {
    std::cerr << kProgram << ": camera " << name << " re-calibrated from --calib" << std::endl;
  }
  if (!loaded->backward_error.empty()) {
    std::cerr << kProgram << ": warning: no backward pass: " << loaded->backward_error << std::endl;
  } else if (options.two_pass && options.backward_pass) {
    std::cerr << kProgram << ": the backward pass measured " << loaded->backward_samples
              << " samples missing forwards and replaced " << loaded->backward_replaced
              << " it saw from more cameras (removing " << loaded->backward_taken_back
              << " of another marker on them)" << std::endl;
  }
  if (!loaded->bridge_error.empty()) {
    std::cerr << kProgram << ": warning: no gap bridge: " << loaded->bridge_error << std::endl;
  } else if (options.two_pass && options.backward_pass && options.bridge_gaps) {
    std::cerr << kProgram << ": the gap bridge measured " << loaded->bridged_samples
              << " samples in short gaps" << std::endl;
  }
  if (options.max_gap > 0) {
    std::cerr << kProgram << ": filled " << loaded->filled_samples << " samples" << std::endl;
  }
  if (options.one_euro) {
    std::cerr << kProgram << ": positions filtered: " << DescribeOneEuro(*options.one_euro)
              << std::endl;
  }
  if (vm.count("snapshot")) {
    SnapshotRequest request{vm["snapshot"].as<int>(), vm["view"].as<std::string>(),
                            vm.count("-o") ? vm["-o"].as<std::string>() : ""};
    return SnapshotHook()(*loaded, request);
  }
  bool any = false;
  for (const std::string& format : ExportFormats()) {
    if (!vm.count(format)) continue;
    any = true;
    const std::string path = vm[format].as<std::string>();
    if (Status s = WriteTakeAs(format, path, *loaded, *skeleton); !s.ok()) return Fail(s.error());
    std::cerr << kProgram << ": wrote " << path << std::endl;
  }
  if (vm.count("analysis")) {
    any = true;
    const std::string path = vm["analysis"].as<std::string>();
    if (Status s = WriteMotionAnalysis(*loaded, path); !s.ok()) return Fail(s.error());
    std::cerr << kProgram << ": wrote " << path << " and " << MotionStatsPath(path) << std::endl;
  }
  if (!any) {
    if (Status s = WriteTakeExports(*loaded, ExportFormats(), *skeleton); !s.ok()) {
      return Fail(s.error());
    }
    const bool analysed = !BonesInTake(loaded->marker_set, loaded->take).empty();
    std::cerr << kProgram << ": wrote take.trc, take.csv, take.c3d, take.bvh"
              << (analysed ? ", take_motion.csv, take_motion_stats.csv" : "") << " in " << dir
              << std::endl;
  }
  return 0;
}

}  // namespace mocap
