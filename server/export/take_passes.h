// The labelling passes of an export over a take's journal (take_export.h): a visitor that
// re-triangulates every group as the pipeline does (one Retriangulator per pass: the first only
// learns, the second labels knowing what the first learnt) and the backward pass that fills
// the second's gaps (backward_fill.h). Internal to the export.
//
// Units: metres, pixels. Threading: one thread per pass object. Failure: the journal is read up
// to its last good record (ScanJournal); a group that cannot be read again for the backward
// pass is an Error naming its byte offset.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/camera/camera.h"
#include "common/formats/marker_take.h"
#include "common/markers/marker_set.h"
#include "common/util/status.h"
#include "server/export/backward_fill.h"
#include "server/export/take_export.h"
#include "server/reconstruction/group_reconstructor.h"
#include "server/take/journal_format.h"

namespace mocap {

struct TakeFrame {
  uint64_t sequence = 0;
  int64_t t_ns = 0;
  std::vector<Eigen::Vector3d> positions_m;  // NaN: missing
  std::vector<float> rms_px;                 // per marker (0: unknown)
  std::vector<uint32_t> segment;             // per marker: Marker3D::track_segment
  // Per marker: bit s set when camera slot s's view measured it (Marker3D::camera_slots below
  // 64); 0: unknown (missing, or filled in later: earlier, backward, bridged).
  std::vector<uint64_t> camera_mask;
};

// A journalled camera's calibration: the --calib one of its name, else the journal's.
inline const Camera& CalibrationOf(const take::JournalCamera& camera,
                                   const std::map<std::string, Camera>& overrides) {
  auto it = overrides.find(camera.name);
  return it != overrides.end() ? it->second : camera.camera_m;
}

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
    cameras_[slot] = std::make_unique<Camera>(CalibrationOf(c, overrides_));
    pointers_[slot] = cameras_[slot].get();
    out_->camera_names[slot] = c.name;
    if (overrides_.count(c.name) && std::find(out_->recalibrated.begin(), out_->recalibrated.end(),
                                              c.name) == out_->recalibrated.end()) {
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
    row.camera_mask.assign(frame.markers.size(), 0);
    for (size_t m = 0; m < frame.markers.size(); ++m) {
      if (!frame.markers[m].position_m) continue;
      row.positions_m[m] = *frame.markers[m].position_m;
      row.rms_px[m] = static_cast<float>(frame.markers[m].rms_reprojection_px);
      row.segment[m] = frame.markers[m].track_segment;
      for (const int slot : frame.markers[m].camera_slots)
        if (slot >= 0 && slot < 64) row.camera_mask[m] |= uint64_t{1} << slot;
    }
    frames_.push_back(std::move(row));
    FillInEarlier(frame.earlier);
    if (end.frame_period_ns > 0) period_ns_ = end.frame_period_ns;
    if (on_group_) on_group_(frames_.size());
  }
  void OnGroupRecords(const take::GroupRecords& records) override {
    if (!learn_only_) group_records_.push_back(records);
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
  std::vector<take::GroupRecords> group_records_;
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

// Labels the take backwards (from `forward`'s end) and fills `forward`'s rows where the
// backward tracks join its own (backward_fill.h). `base`/`size`: the journal the forward pass
// read; rows of `markers` markers. Returns the samples filled and replaced; on an error
// `forward` is as it was.
StatusOr<BackwardFillCounts> FillFromBackward(const uint8_t* base, size_t size,
                                              Retriangulator* forward,
                                              const std::map<std::string, Camera>& overrides,
                                              size_t markers,
                                              const std::function<void(double)>& progress);

// Bridges `forward`'s short gaps from the groups' own 2D points (gap_bridge.h). Returns the
// samples taken; on an error `forward` is as it was.
StatusOr<int> BridgeGaps(const uint8_t* base, size_t size, Retriangulator* forward,
                         const std::map<std::string, Camera>& overrides, size_t markers);

}  // namespace mocap
