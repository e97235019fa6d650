#include "server/export/take_passes.h"

#include <algorithm>

#include "server/export/backward_fill.h"
#include "server/export/gap_bridge.h"

namespace mocap {
namespace {

// One group read again from the journal.
struct GroupReader : take::JournalVisitor {
  void OnGroup(const Group& g, const take::GroupEnd& e) override {
    group = g;
    end = e;
  }
  std::optional<Group> group;
  take::GroupEnd end;
};

// Per slot, the camera event in force when group k was recorded (the last of that slot before
// it): its index + 1, 0 for none.
std::vector<size_t> CameraEventsAt(const std::vector<take::JournalCamera>& cameras, size_t k) {
  std::vector<size_t> events;
  for (size_t e = 0; e < cameras.size() && cameras[e].first_group <= k; ++e) {
    const size_t slot = static_cast<size_t>(cameras[e].slot);
    if (events.size() <= slot) events.resize(slot + 1, 0);
    events[slot] = e + 1;
  }
  return events;
}

// Group k of the journal, read again; `pass` names who asked in the error.
StatusOr<GroupReader> ReadGroupAgain(const uint8_t* base, size_t size,
                                     const std::vector<take::GroupRecords>& records, size_t k,
                                     const std::string& pass) {
  GroupReader reader;
  const take::JournalScan scan = take::ScanGroupRecords(base, size, records[k], &reader);
  if (!reader.group) {
    return Error{pass + ": group " + std::to_string(k) + " at byte " +
                 std::to_string(records[k].records.begin) + " could not be read again" +
                 (scan.dropped ? ": " + scan.dropped->reason : std::string())};
  }
  return reader;
}

// The rows of `forward`'s groups labelled from the last group to the first, time reversed
// (sequence numbers mirrored), by a labeller that starts where `forward` ended: knowing what it
// learnt over the take, with its live tracks (MarkerLabeller::StartReversed); rows in forward
// order, each of `markers` markers.
StatusOr<BackwardPassRows> LabelBackwards(const uint8_t* base, size_t size,
                                          const Retriangulator& forward,
                                          const std::map<std::string, Camera>& overrides,
                                          size_t markers,
                                          const std::function<void(double)>& progress) {
  LoadedTake scratch;
  Retriangulator backward(overrides, &scratch, nullptr);
  if (forward.marker_set_) backward.OnMarkerSet(*forward.marker_set_);
  uint64_t last_sequence = 0;
  for (const TakeFrame& f : forward.frames_) last_sequence = std::max(last_sequence, f.sequence);
  backward.StartReversed(forward, last_sequence);
  const auto& records = forward.group_records_;
  std::vector<size_t> slot_event;  // per slot: the camera event in use + 1 (0: none)
  for (size_t k = records.size(); k-- > 0;) {
    const std::vector<size_t> wanted = CameraEventsAt(forward.camera_events_, k);
    slot_event.resize(std::max(slot_event.size(), wanted.size()), 0);
    for (size_t slot = 0; slot < wanted.size(); ++slot) {
      if (wanted[slot] != 0 && wanted[slot] != slot_event[slot]) {
        backward.OnCamera(forward.camera_events_[wanted[slot] - 1]);
        slot_event[slot] = wanted[slot];
      }
    }
    auto reader = ReadGroupAgain(base, size, records, k, "backward pass");
    if (!reader.ok()) return Error{reader.error()};
    reader->group->sequence = last_sequence - reader->group->sequence;
    backward.OnGroup(*reader->group, reader->end);
    if (progress && k % 256 == 0) progress(1.0 - static_cast<double>(k) / records.size());
  }
  const size_t groups = backward.frames_.size();
  BackwardPassRows rows{PassRows(groups), {}, {}, {}};
  rows.rms_px.resize(groups);
  rows.segment.resize(groups);
  rows.camera_mask.resize(groups);
  for (size_t k = 0; k < groups; ++k) {
    TakeFrame& frame = backward.frames_[groups - 1 - k];
    rows.positions_m[k] = std::move(frame.positions_m);
    rows.positions_m[k].resize(markers, MarkerTake::Missing());
    rows.rms_px[k] = std::move(frame.rms_px);
    rows.rms_px[k].resize(markers, 0.0f);
    rows.segment[k] = std::move(frame.segment);
    rows.segment[k].resize(markers, 0);
    rows.camera_mask[k] = std::move(frame.camera_mask);
    rows.camera_mask[k].resize(markers, 0);
  }
  return rows;
}

}  // namespace

StatusOr<BackwardFillCounts> FillFromBackward(const uint8_t* base, size_t size,
                                              Retriangulator* forward,
                                              const std::map<std::string, Camera>& overrides,
                                              size_t markers,
                                              const std::function<void(double)>& progress) {
  auto backward = LabelBackwards(base, size, *forward, overrides, markers, progress);
  if (!backward.ok()) return Error{backward.error()};
  PassRows rows(forward->frames_.size());
  CameraMasks cameras(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    rows[k] = std::move(forward->frames_[k].positions_m);
    rows[k].resize(markers, MarkerTake::Missing());
    cameras[k] = forward->frames_[k].camera_mask;
  }
  std::vector<std::vector<bool>> changed;
  // rows unchanged on an error
  auto counts = FillFromBackwardPass(&rows, cameras, *backward, &changed);
  for (size_t k = 0; k < rows.size(); ++k) {
    TakeFrame& frame = forward->frames_[k];
    frame.positions_m = std::move(rows[k]);
    if (!counts.ok()) continue;
    // A replaced point's error and cameras are the backward pass's (a filled one's unknown).
    for (size_t m = 0; m < markers && m < frame.camera_mask.size(); ++m) {
      if (!changed[k][m] || frame.camera_mask[m] == 0) continue;
      frame.camera_mask[m] = backward->camera_mask[k][m];
      if (m < frame.rms_px.size()) frame.rms_px[m] = backward->rms_px[k][m];
    }
  }
  return counts;
}

StatusOr<int> BridgeGaps(const uint8_t* base, size_t size, Retriangulator* forward,
                         const std::map<std::string, Camera>& overrides, size_t markers) {
  const auto& events = forward->camera_events_;
  std::vector<std::optional<Camera>> event_cameras(events.size());  // built when first needed
  const GroupViewsFn views_of = [&](size_t k) -> StatusOr<std::vector<BridgeView>> {
    if (k >= forward->group_records_.size())
      return Error{"gap bridge: group " + std::to_string(k) + " has no journal records"};
    auto reader = ReadGroupAgain(base, size, forward->group_records_, k, "gap bridge");
    if (!reader.ok()) return Error{reader.error()};
    const std::vector<size_t> in_force = CameraEventsAt(events, k);
    std::vector<BridgeView> views;
    for (const View& v : reader->group->views) {
      const size_t slot = static_cast<size_t>(v.camera_slot);
      if (slot >= in_force.size() || in_force[slot] == 0) continue;
      const size_t e = in_force[slot] - 1;
      if (!event_cameras[e]) event_cameras[e] = CalibrationOf(events[e], overrides);
      BridgeView view{&*event_cameras[e], {}, {}, v.camera_slot};
      for (const auto& p : v.frame.points) {
        if (protocol::IsGivenPosition(p)) continue;  // names a marker, measures nothing
        view.points_px.emplace_back(p.x, p.y);
        view.area_px.push_back(p.area_px);
      }
      views.push_back(std::move(view));
    }
    return views;
  };
  PassRows rows(forward->frames_.size());
  std::vector<std::vector<float>> rms_px(rows.size());
  CameraMasks camera_masks(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    rows[k] = forward->frames_[k].positions_m;
    rows[k].resize(markers, MarkerTake::Missing());
    rms_px[k] = forward->frames_[k].rms_px;
    camera_masks[k] = forward->frames_[k].camera_mask;
  }
  std::vector<std::vector<bool>> bridged;
  auto count = BridgeShortGaps(&rows, rms_px, camera_masks, views_of, &bridged);
  if (!count.ok()) return count;  // the rows stand
  for (size_t k = 0; k < rows.size(); ++k) forward->frames_[k].positions_m = std::move(rows[k]);
  return count;
}

}  // namespace mocap
