#include "server/export/take_export.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "common/camera/camera_io.h"
#include "common/formats/bvh_writer.h"
#include "common/formats/c3d_writer.h"
#include "common/formats/csv_writer.h"
#include "common/formats/motion_analysis.h"
#include "common/formats/trc_writer.h"
#include "common/util/atomic_file.h"
#include "server/export/filters.h"
#include "server/export/take_passes.h"
#include "server/take/journal_file.h"
#include "server/take/take_folder.h"

namespace mocap {
namespace {

constexpr int64_t kMaxRows = 10'000'000;  // a day at 120 Hz: guards against a wild sequence

double RateHz(int64_t period_ns) {
  if (period_ns <= 0) return 0;
  const double hz = 1e9 / static_cast<double>(period_ns);
  const double whole = std::round(hz);
  return std::abs(hz - whole) <= 0.01 * whole ? whole : hz;
}

MarkerTake BuildRows(const std::vector<TakeFrame>& frames, const std::vector<std::string>& names,
                     double rate_hz, SyncMode mode, LengthUnit units) {
  MarkerTake take;
  take.marker_names = names;
  take.frame_rate_hz = rate_hz;
  take.units = units;
  take.up_axis = UpAxis::kZ;
  if (frames.empty()) return take;
  const double scale = 1.0 / MetresPerUnit(units);
  const double period_ns = rate_hz > 0 ? 1e9 / rate_hz : 1;
  const int64_t first_seq = static_cast<int64_t>(frames.front().sequence);
  const int64_t first_t = frames.front().t_ns;
  auto row_of = [&](const TakeFrame& f) -> int64_t {
    if (mode == SyncMode::kSequence || rate_hz <= 0) {
      return static_cast<int64_t>(f.sequence) - first_seq;
    }
    return std::llround((f.t_ns - first_t) / period_ns);
  };
  int64_t rows = 0;
  for (const TakeFrame& f : frames) rows = std::max(rows, row_of(f) + 1);
  rows = std::min(rows, kMaxRows);
  take.first_frame = mode == SyncMode::kSequence ? static_cast<int>(first_seq + 1) : 1;
  const int markers = static_cast<int>(names.size());
  take.positions.assign(rows, std::vector<Eigen::Vector3d>(markers, MarkerTake::Missing()));
  std::vector<bool> taken(rows, false);
  for (const TakeFrame& f : frames) {
    const int64_t row = row_of(f);
    if (row < 0 || row >= rows || taken[row]) continue;  // the first group of a row wins
    taken[row] = true;
    for (int m = 0; m < markers && m < static_cast<int>(f.positions_m.size()); ++m) {
      if (std::isfinite(f.positions_m[m].x())) take.positions[row][m] = f.positions_m[m] * scale;
    }
  }
  return take;
}

StatusOr<std::map<std::string, Camera>> ReadOverrides(const std::string& dir) {
  std::map<std::string, Camera> overrides;
  if (dir.empty()) return overrides;
  auto rig = ReadRig(dir);
  if (!rig.ok()) return Error{"--calib " + rig.error()};
  for (const NamedCamera& c : *rig) overrides[c.name] = c.camera.InUnits(LengthUnit::kMetre);
  return overrides;
}

}  // namespace

StatusOr<LoadedTake> LoadTake(const std::string& take_dir, const ExportOptions& options) {
  if (Status ok = take::CheckTakeFolder(take_dir); !ok.ok()) return Error{ok.error()};
  auto overrides = ReadOverrides(options.calib_dir);
  if (!overrides.ok()) return Error{overrides.error()};
  auto file = take::MappedFile::Open(take::JournalPath(take_dir));
  if (!file.ok()) return Error{file.error()};
  LoadedTake loaded;
  loaded.dir = take_dir;
  const uint8_t* base = (*file)->data();
  const size_t size = (*file)->size();
  const auto progress_from = [&](double start, double share) -> std::function<void(double)> {
    if (!options.progress) return nullptr;
    return [&options, start, share](double f) { options.progress(start + share * f); };
  };
  // Shares of the progress: the first pass, the second, the backward one.
  const bool backward = options.two_pass && options.backward_pass;
  const double first_share = options.two_pass ? (backward ? 1.0 / 3 : 0.5) : 0;
  const double backward_share = backward ? 1.0 / 3 : 0;
  std::optional<LoadedTake> first_pass_out;
  std::optional<Retriangulator> first_pass;
  if (options.two_pass) {
    first_pass_out.emplace();
    first_pass.emplace(*overrides, &*first_pass_out, nullptr);
    first_pass->SetProgress(progress_from(0, first_share), size);
    first_pass->SetReplacementMarkerSet(options.marker_set);
    first_pass->SetLearnOnly();
    take::ScanJournal(base, size, &*first_pass);
  }
  Retriangulator visitor(*overrides, &loaded, nullptr);
  visitor.SetProgress(progress_from(first_share, 1 - first_share - backward_share), size);
  visitor.SetReplacementMarkerSet(options.marker_set);
  if (first_pass) visitor.PrimeFrom(*first_pass);
  loaded.scan = take::ScanJournal(base, size, &visitor);
  if (!loaded.scan.header_ok) {
    return Error{take::JournalPath(take_dir) + ": " + loaded.scan.dropped->reason};
  }
  if (!visitor.replacement_error_.empty()) return Error{visitor.replacement_error_};
  if (options.marker_set && !visitor.marker_set_)
    return Error{"--markers: the take has no marker set to replace"};
  if (visitor.marker_set_) {
    loaded.marker_set = *visitor.marker_set_;
  } else {
    for (int i = 0; i <= visitor.max_label_; ++i)
      loaded.marker_set.names.push_back("M" + std::to_string(i));
  }
  if (backward) {
    auto counts = FillFromBackward(base, size, &visitor, *overrides, loaded.marker_set.names.size(),
                                   progress_from(1 - backward_share, backward_share));
    if (counts.ok()) {
      loaded.backward_samples = counts->filled;
      loaded.backward_replaced = counts->replaced;
      loaded.backward_taken_back = counts->taken_back;
    } else {  // the forward result stands
      loaded.backward_error = take::JournalPath(take_dir) + ": " + counts.error();
    }
  }
  if (backward && options.bridge_gaps) {
    auto taken = BridgeGaps(base, size, &visitor, *overrides, loaded.marker_set.names.size());
    if (taken.ok()) {
      loaded.bridged_samples = *taken;
    } else {
      loaded.bridge_error = take::JournalPath(take_dir) + ": " + taken.error();
    }
  }
  const int64_t period =
      loaded.info.configured_period_ns > 0 ? loaded.info.configured_period_ns : visitor.period_ns_;
  loaded.take = BuildRows(visitor.frames_, loaded.marker_set.names, RateHz(period),
                          loaded.info.sync_mode, options.units);
  if (options.max_gap > 0) {
    loaded.filled = FillGaps(&loaded.take, options.max_gap);
    for (const auto& row : loaded.filled)
      loaded.filled_samples += std::count(row.begin(), row.end(), true);
  }
  if (options.one_euro) {
    Status filtered = OneEuroTake(&loaded.take, *options.one_euro);
    if (!filtered.ok()) return Error{filtered.error()};
  }
  if (options.lowpass_hz > 0) {
    Status filtered = LowpassButterworth(&loaded.take, options.lowpass_hz);
    if (!filtered.ok()) return Error{filtered.error()};
  }
  return loaded;
}

const std::vector<std::string>& ExportFormats() {
  static const std::vector<std::string> formats = {"trc", "csv", "c3d", "bvh"};
  return formats;
}

Status WriteTakeAs(const std::string& format, const std::string& path, const LoadedTake& loaded,
                   BvhSkeleton skeleton) {
  if (format == "trc") return WriteTrcFile(path, loaded.take);
  if (format == "csv") return WriteCsvFile(path, loaded.take);
  if (format == "c3d") return WriteC3dFile(path, loaded.take, C3dWriteOptions{loaded.filled});
  if (format == "bvh") {
    BvhOptions options{loaded.marker_set.reference, skeleton, {}};
    if (skeleton == BvhSkeleton::kRotational) {
      options.bones = BonesInTake(loaded.marker_set, loaded.take);
      if (options.bones.empty()) {
        return Error{path + ": a rotational BVH needs the marker set's bones; this take has none"};
      }
    }
    return WriteBvhFile(path, loaded.take, options);
  }
  return Error{path + ": unknown export format '" + format + "' (trc, csv, c3d, bvh)"};
}

Status WriteTakeExports(const LoadedTake& loaded, const std::vector<std::string>& formats,
                        BvhSkeleton skeleton) {
  for (const std::string& format : formats) {
    const std::string path = (std::filesystem::path(loaded.dir) / ("take." + format)).string();
    if (Status written = WriteTakeAs(format, path, loaded, skeleton); !written.ok()) return written;
  }
  if (BonesInTake(loaded.marker_set, loaded.take).empty()) return OkStatus();
  return WriteMotionAnalysis(loaded,
                             (std::filesystem::path(loaded.dir) / kMotionCsvFileName).string());
}

Status WriteMotionAnalysis(const LoadedTake& loaded, const std::string& csv_path) {
  const std::vector<Bone> bones = BonesInTake(loaded.marker_set, loaded.take);
  if (bones.empty()) {
    return Error{csv_path +
                 ": the motion analysis needs the marker set's bones; this take has none"};
  }
  return WriteMotionCsvFiles(csv_path, AnalyzeMotion(loaded.take, bones));
}

Status WriteTakeState(const LoadedTake& loaded, const std::string& state) {
  nlohmann::json json;
  json["state"] = state;
  json["take"] = loaded.info.take_name;
  json["frames"] = loaded.take.frame_count();
  json["first_frame"] = loaded.take.first_frame;
  json["markers"] = loaded.take.marker_names;
  json["frame_rate_hz"] = loaded.take.frame_rate_hz;
  json["sync"] = loaded.info.sync_mode == SyncMode::kSequence ? "seq" : "time";
  json["cameras"] = loaded.camera_names;
  json["groups"] = loaded.scan.groups;
  json["backward_pass_samples"] = loaded.backward_samples;
  json["backward_pass_replaced"] = loaded.backward_replaced;
  json["backward_pass_taken_back"] = loaded.backward_taken_back;
  if (!loaded.backward_error.empty()) json["backward_pass_error"] = loaded.backward_error;
  json["bridged_samples"] = loaded.bridged_samples;
  if (!loaded.bridge_error.empty()) json["bridge_error"] = loaded.bridge_error;
  json["journal_records"] = loaded.scan.records;
  json["journal_good_bytes"] = loaded.scan.good_bytes;
  json["journal_finished"] = loaded.scan.finished;
  json["incomplete_group_views"] = loaded.scan.incomplete_views;
  json["late_views"] = loaded.scan.late_views;
  json["unmerged_late_views"] = loaded.scan.unmerged_late_views;
  if (loaded.scan.dropped) {
    json["dropped"] = {{"offset_bytes", loaded.scan.dropped->offset},
                       {"bytes", loaded.scan.dropped->bytes},
                       {"reason", loaded.scan.dropped->reason}};
  }
  const std::string path = (std::filesystem::path(loaded.dir) / take::kTakeStateFileName).string();
  return WriteFileAtomically(path, json.dump(2) + "\n");
}

}  // namespace mocap
