#include "server/export/take_export.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "common/camera/camera_io.h"
#include "common/formats/bvh_writer.h"
#include "common/formats/c3d_writer.h"
#include "common/formats/csv_writer.h"
#include "common/formats/motion_analysis.h"
#include "common/formats/trc_writer.h"
#include "common/util/atomic_file.h"
#include "server/export/backward_fill.h"
#include "server/export/filters.h"
#include "server/reconstruction/group_reconstructor.h"
#include "server/take/journal_file.h"
#include "server/take/take_folder.h"

namespace mocap {
namespace {

constexpr int64_t kMaxRows = 10'000'000;  // a day at 120 Hz: guards against a wild sequence

struct TakeFrame {
  uint64_t sequence = 0;
  int64_t t_ns = 0;
  std::vector<Eigen::Vector3d> positions_m;  // NaN: missing
  std::vector<float> rms_px;                  // per marker (0: unknown)
  std::vector<uint32_t> segment;              // per marker: Marker3D::track_segment
};

// Re-triangulates every group as the scanner delivers it.
class Retriangulator : public take::JournalVisitor {
 public:
  Retriangulator(std::map<std::string, Camera> overrides, LoadedTake* out,
                 std::function<void(uint64_t)> on_group)
      : overrides_(std::move(overrides)), out_(out), on_group_(std::move(on_group)) {}

  void OnInfo(const take::TakeInfo& info) override { out_->info = info; }
  void OnCamera(const take::JournalCamera& c) override {
    const size_t slot = static_cast<size_t>(c.slot);
    if (cameras_.size() <= slot) {
      cameras_.resize(slot + 1);
      pointers_.resize(slot + 1, nullptr);
      out_->camera_names.resize(slot + 1);
    }
    if (!learn_only_) camera_events_.push_back(c);
    auto it = overrides_.find(c.name);
    cameras_[slot] = std::make_unique<Camera>(it != overrides_.end() ? it->second : c.camera_m);
    pointers_[slot] = cameras_[slot].get();
    out_->camera_names[slot] = c.name;
    if (it != overrides_.end() &&
        std::find(out_->recalibrated.begin(), out_->recalibrated.end(), c.name) ==
            out_->recalibrated.end()) {
      out_->recalibrated.push_back(c.name);
    }
  }
  void OnMarkerSet(const MarkerSet& set) override {
    if (replacement_ && replacement_->names != set.names) {
      if (replacement_error_.empty())
        replacement_error_ = "--markers: its " + std::to_string(replacement_->size()) +
                             " marker names are not the take's " + std::to_string(set.size()) +
                             " in the same order";
      return;
    }
    marker_set_ = replacement_ ? *replacement_ : set;
    reconstructor_.SetMarkerSet(*marker_set_);
  }
  void SetReplacementMarkerSet(const std::optional<MarkerSet>& set) { replacement_ = set; }
  void SetLearnOnly() { learn_only_ = true; }
  void PrimeFrom(const Retriangulator& learnt) { reconstructor_.PrimeFrom(learnt.reconstructor_); }
  void StartReversed(const Retriangulator& forward, uint64_t mirror_sequence) {
    reconstructor_.StartReversed(forward.reconstructor_, mirror_sequence);
  }
  std::string replacement_error_;  // the take's set does not match the replacement
  void OnGroup(const Group& group, const take::GroupEnd& end) override {
    int count = marker_set_ ? marker_set_->size() : 0;
    if (!marker_set_) {
      for (const View& v : group.views) {
        for (const auto& p : v.frame.points) max_label_ = std::max(max_label_, p.marker_index);
      }
      count = max_label_ + 1;
    }
    // As live (the journal keeps the clients' raw labels).
    Frame3D frame = reconstructor_.Reconstruct(group, pointers_, count);
    if (learn_only_) return;  // a first pass keeps what the labeller learnt, not the rows
    TakeFrame row{frame.sequence, frame.t_ns, {}};
    row.positions_m.assign(frame.markers.size(), MarkerTake::Missing());
    row.rms_px.assign(frame.markers.size(), 0.0f);
    row.segment.assign(frame.markers.size(), 0);
    for (size_t m = 0; m < frame.markers.size(); ++m) {
      if (!frame.markers[m].position_m) continue;
      row.positions_m[m] = *frame.markers[m].position_m;
      row.rms_px[m] = static_cast<float>(frame.markers[m].rms_reprojection_px);
      row.segment[m] = frame.markers[m].track_segment;
    }
    frames_.push_back(std::move(row));
    FillInEarlier(frame.earlier);
    if (end.frame_period_ns > 0) period_ns_ = end.frame_period_ns;
    if (on_group_) on_group_(frames_.size());
  }
  void OnGroupRecords(uint64_t begin, uint64_t end) override {
    if (!learn_only_) group_records_.emplace_back(begin, end);
  }
  // Markers named late (Frame3D::earlier) get their measurements of the groups before.
  void FillInEarlier(const std::vector<EarlierMeasurement>& earlier) {
    for (const EarlierMeasurement& e : earlier) {
      auto row = std::find_if(frames_.rbegin(), frames_.rend(),
                              [&](const TakeFrame& f) { return f.sequence == e.sequence; });
      if (row == frames_.rend() || e.marker < 0 ||
          static_cast<size_t>(e.marker) >= row->positions_m.size())
        continue;
      Eigen::Vector3d& at = row->positions_m[e.marker];
      if (!std::isfinite(at.x())) at = e.position_m;
    }
  }
  void OnProgress(uint64_t offset) override {
    if (progress_ && size_ > 0) progress_(static_cast<double>(offset) / static_cast<double>(size_));
  }
  void SetProgress(std::function<void(double)> progress, size_t size) {
    progress_ = std::move(progress);
    size_ = size;
  }
  void OnTakeEnd(const take::TakeEnd& end) override {
    if (end.frame_period_ns > 0) period_ns_ = end.frame_period_ns;
  }

  std::optional<MarkerSet> marker_set_;
  std::optional<MarkerSet> replacement_;  // ExportOptions::marker_set
  bool learn_only_ = false;               // SetLearnOnly
  int max_label_ = -1;
  int64_t period_ns_ = 0;
  std::vector<TakeFrame> frames_;
  // Per row of frames_: its records in the journal (OnGroupRecords).
  std::vector<std::pair<uint64_t, uint64_t>> group_records_;
  // The Camera records in order; first_group counts the groups before each.
  std::vector<take::JournalCamera> camera_events_;

 private:
  std::map<std::string, Camera> overrides_;
  LoadedTake* out_;
  std::function<void(uint64_t)> on_group_;
  std::vector<std::unique_ptr<Camera>> cameras_;
  std::vector<const Camera*> pointers_;
  std::function<void(double)> progress_;
  size_t size_ = 0;
  GroupReconstructor reconstructor_;
};

// One group read again from the journal.
struct GroupReader : take::JournalVisitor {
  void OnGroup(const Group& g, const take::GroupEnd& e) override {
    group = g;
    end = e;
  }
  std::optional<Group> group;
  take::GroupEnd end;
};

// The rows of `forward`'s groups labelled from the last group to the first, time reversed
// (sequence numbers mirrored), by a labeller that starts where `forward` ended: knowing what it
// learnt over the take, with its live tracks (MarkerLabeller::StartReversed); rows in forward
// order, each of `markers` markers.
StatusOr<BackwardPassRows> LabelBackwards(const uint8_t* base, size_t size, const Retriangulator& forward,
                                  const std::map<std::string, Camera>& overrides, size_t markers,
                                  const std::function<void(double)>& progress) {
  LoadedTake scratch;
  Retriangulator backward(overrides, &scratch, nullptr);
  if (forward.marker_set_) backward.OnMarkerSet(*forward.marker_set_);
  uint64_t last_sequence = 0;
  for (const TakeFrame& f : forward.frames_) last_sequence = std::max(last_sequence, f.sequence);
  backward.StartReversed(forward, last_sequence);
  const auto& records = forward.group_records_;
  const auto& cameras = forward.camera_events_;
  std::vector<size_t> slot_event;  // per slot: the camera event in use + 1 (0: none)
  for (size_t k = records.size(); k-- > 0;) {
    // The cameras as they were when group k was recorded: the last event of each slot before it.
    std::vector<size_t> wanted(slot_event.size(), 0);
    for (size_t e = 0; e < cameras.size() && cameras[e].first_group <= k; ++e) {
      const size_t slot = static_cast<size_t>(cameras[e].slot);
      if (wanted.size() <= slot) wanted.resize(slot + 1, 0);
      wanted[slot] = e + 1;
    }
    slot_event.resize(std::max(slot_event.size(), wanted.size()), 0);
    for (size_t slot = 0; slot < wanted.size(); ++slot) {
      if (wanted[slot] != 0 && wanted[slot] != slot_event[slot]) {
        backward.OnCamera(cameras[wanted[slot] - 1]);
        slot_event[slot] = wanted[slot];
      }
    }
    GroupReader reader;
    const take::JournalScan scan =
        take::ScanJournalRecords(base, size, records[k].first, records[k].second, &reader);
    if (!reader.group) {
      return Error{"backward pass: group " + std::to_string(k) + " at byte " +
                   std::to_string(records[k].first) + " could not be read again" +
                   (scan.dropped ? ": " + scan.dropped->reason : std::string())};
    }
    reader.group->sequence = last_sequence - reader.group->sequence;
    backward.OnGroup(*reader.group, reader.end);
    if (progress && k % 256 == 0) progress(1.0 - static_cast<double>(k) / records.size());
  }
  const size_t groups = backward.frames_.size();
  BackwardPassRows rows{PassRows(groups), {}, {}};
  rows.rms_px.resize(groups);
  rows.segment.resize(groups);
  for (size_t k = 0; k < groups; ++k) {
    TakeFrame& frame = backward.frames_[groups - 1 - k];
    rows.positions_m[k] = std::move(frame.positions_m);
    rows.positions_m[k].resize(markers, MarkerTake::Missing());
    rows.rms_px[k] = std::move(frame.rms_px);
    rows.rms_px[k].resize(markers, 0.0f);
    rows.segment[k] = std::move(frame.segment);
    rows.segment[k].resize(markers, 0);
  }
  return rows;
}

// The forward rows' gaps filled from the backward pass (backward_fill.h); the samples taken.
StatusOr<int> FillFromBackward(const uint8_t* base, size_t size, Retriangulator* forward,
                               const std::map<std::string, Camera>& overrides, size_t markers,
                               const std::function<void(double)>& progress) {
  auto backward = LabelBackwards(base, size, *forward, overrides, markers, progress);
  if (!backward.ok()) return Error{backward.error()};
  PassRows rows(forward->frames_.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    rows[k] = forward->frames_[k].positions_m;
    rows[k].resize(markers, MarkerTake::Missing());
  }
  std::vector<std::vector<bool>> taken;
  auto count = FillFromBackwardPass(&rows, *backward, &taken);
  if (!count.ok()) return Error{count.error()};
  for (size_t k = 0; k < rows.size(); ++k) forward->frames_[k].positions_m = std::move(rows[k]);
  return *count;
}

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
    for (int i = 0; i <= visitor.max_label_; ++i) loaded.marker_set.names.push_back("M" + std::to_string(i));
  }
  if (backward) {
    auto taken = FillFromBackward(base, size, &visitor, *overrides, loaded.marker_set.names.size(),
                                  progress_from(1 - backward_share, backward_share));
    if (!taken.ok()) return Error{take::JournalPath(take_dir) + ": " + taken.error()};
    loaded.backward_samples = *taken;
  }
  const int64_t period = loaded.info.configured_period_ns > 0 ? loaded.info.configured_period_ns
                                                              : visitor.period_ns_;
  loaded.take = BuildRows(visitor.frames_, loaded.marker_set.names, RateHz(period),
                          loaded.info.sync_mode, options.units);
  if (options.max_gap > 0) {
    loaded.filled = FillGaps(&loaded.take, options.max_gap);
    for (const auto& row : loaded.filled) loaded.filled_samples += std::count(row.begin(), row.end(), true);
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
  json["journal_records"] = loaded.scan.records;
  json["journal_good_bytes"] = loaded.scan.good_bytes;
  json["journal_finished"] = loaded.scan.finished;
  json["incomplete_group_views"] = loaded.scan.incomplete_views;
  if (loaded.scan.dropped) {
    json["dropped"] = {{"offset_bytes", loaded.scan.dropped->offset},
                       {"bytes", loaded.scan.dropped->bytes},
                       {"reason", loaded.scan.dropped->reason}};
  }
  const std::string path = (std::filesystem::path(loaded.dir) / take::kTakeStateFileName).string();
  return WriteFileAtomically(path, json.dump(2) + "\n");
}

}  // namespace mocap
