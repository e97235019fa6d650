#include "server/marker_labeller.h"

#include <algorithm>
#include <cmath>

namespace mocap {
namespace {

struct Candidate {
  double distance_px;
  int marker;
  int point;
};

}  // namespace

void MarkerLabeller::Relabel(Group* group, const std::vector<const Camera*>& cameras_by_slot,
                             int marker_count) const {
  for (View& view : group->views) {
    const int slot = view.camera_slot;
    if (slot < 0 || slot >= static_cast<int>(cameras_by_slot.size())) continue;
    if (cameras_by_slot[slot] == nullptr) continue;
    RelabelView(&view, *cameras_by_slot[slot], group->sequence, marker_count);
  }
}

void MarkerLabeller::RelabelView(View* view, const Camera& camera, uint64_t sequence,
                                 int marker_count) const {
  std::vector<protocol::Point2D>& points = view->frame.points;
  const int tracked = std::min(marker_count, static_cast<int>(tracks_.size()));
  // Predicted pixel of every live track in this camera.
  std::vector<Eigen::Vector2d> predicted(tracked);
  std::vector<bool> predicts(tracked, false);
  for (int m = 0; m < tracked; ++m) {
    const Track& t = tracks_[m];
    const int64_t ahead = static_cast<int64_t>(sequence) - static_cast<int64_t>(t.sequence);
    if (!t.live || ahead < 0 || ahead > options_.max_coast_groups) continue;
    const auto pixel =
        camera.ProjectToPixel(t.position_m + static_cast<double>(ahead) * t.velocity_m_per_group);
    if (!pixel) continue;
    predicted[m] = *pixel;
    predicts[m] = true;
  }
  // Candidates within the gate; a point two predictions reach almost equally is ambiguous.
  std::vector<Candidate> candidates;
  std::vector<bool> ambiguous(points.size(), false);
  for (size_t p = 0; p < points.size(); ++p) {
    const Eigen::Vector2d at(points[p].x, points[p].y);
    double nearest = INFINITY, second = INFINITY;
    for (int m = 0; m < tracked; ++m) {
      if (!predicts[m]) continue;
      const double d = (predicted[m] - at).norm();
      if (d < nearest) second = nearest, nearest = d;
      else if (d < second) second = d;
      if (d <= options_.gate_px) candidates.push_back({d, m, static_cast<int>(p)});
    }
    ambiguous[p] = second <= nearest + options_.ambiguity_margin_px && second <= options_.gate_px;
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.distance_px < b.distance_px; });
  std::vector<int> label_of_point(points.size(), protocol::kUnlabeled);
  std::vector<bool> marker_taken(marker_count, false), point_taken(points.size(), false);
  for (const Candidate& c : candidates) {
    if (marker_taken[c.marker] || point_taken[c.point]) continue;
    point_taken[c.point] = true;  // claimed: by this marker, or by nobody if ambiguous
    if (ambiguous[c.point]) continue;
    marker_taken[c.marker] = true;
    label_of_point[c.point] = c.marker;
  }
  // Markers without a live track keep the client's label on unclaimed points.
  for (size_t p = 0; p < points.size(); ++p) {
    const int client_label = points[p].marker_index;
    if (point_taken[p] || client_label < 0 || client_label >= marker_count) continue;
    const bool has_track = client_label < tracked && predicts[client_label];
    if (has_track || marker_taken[client_label]) continue;
    marker_taken[client_label] = true;
    label_of_point[p] = client_label;
  }
  for (size_t p = 0; p < points.size(); ++p) points[p].marker_index = label_of_point[p];
}

void MarkerLabeller::Update(const Frame3D& frame) {
  if (tracks_.size() < frame.markers.size()) tracks_.resize(frame.markers.size());
  for (size_t m = 0; m < frame.markers.size(); ++m) {
    const Marker3D& marker = frame.markers[m];
    Track& t = tracks_[m];
    if (!marker.position_m) {
      const int64_t since = static_cast<int64_t>(frame.sequence) - static_cast<int64_t>(t.sequence);
      if (t.live && since > options_.max_coast_groups) t.live = false;
      continue;
    }
    // A track starts only from a point that 3+ cameras agree on: two views alone can agree on a
    // wrong pair of blobs (near the epipolar line), and a wrong track would perpetuate itself.
    if (!t.live && static_cast<int>(marker.camera_slots.size()) < options_.min_views_to_start)
      continue;
    const int64_t gap = static_cast<int64_t>(frame.sequence) - static_cast<int64_t>(t.sequence);
    if (t.live && gap > 0 && gap <= options_.max_coast_groups)
      t.velocity_m_per_group = (*marker.position_m - t.position_m) / static_cast<double>(gap);
    else
      t.velocity_m_per_group.setZero();
    t.position_m = *marker.position_m;
    t.sequence = frame.sequence;
    t.live = true;
  }
}

}  // namespace mocap
