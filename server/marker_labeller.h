// Server-side labelling by reprojection: the 3D tracks carry every marker's identity back to each
// camera's 2D points, so that a camera whose 2D tracker swapped two labels (crowded markers two
// pixels apart, crossing limbs) or lost one cannot corrupt the 3D marker.
//
// Per group, for every marker with a live 3D track (measured within `max_coast_groups`), its
// constant-velocity prediction is projected into each camera; each camera's points (labelled
// or not) are then assigned to the predicted markers by ascending pixel distance within
// `gate_px`, one point per marker and one marker per point. A point that two predictions reach
// almost equally (a merged blob) is given to neither. Markers without a live track keep the
// client's labels (as initialized by the user or the synthetic truth) on the points no track
// claimed. After triangulation, Update() feeds the results back into the tracks.
//
// Units: pixels (distorted image), metres; groups are counted by sequence number.
// Threading: bound to one thread (the pipeline). Failure: none; a marker no camera confirms
// simply coasts and then falls back to the clients' labels.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/camera/camera.h"
#include "server/frame3d.h"
#include "server/frame_synchronizer.h"

namespace mocap {

struct MarkerLabellerOptions {
  double gate_px = 4.0;          // a point farther than this from a prediction is not that marker
  double ambiguity_margin_px = 1.0;  // second-nearest prediction within nearest + this: ambiguous
  int max_coast_groups = 5;      // a track predicts this many groups past its last measurement
  int min_views_to_start = 2;    // inlier views needed to start a track
};

class MarkerLabeller {
 public:
  explicit MarkerLabeller(MarkerLabellerOptions options = {}) : options_(options) {}

  // Rewrites the marker_index of every point of `group` (see the header comment).
  void Relabel(Group* group, const std::vector<const Camera*>& cameras_by_slot,
               int marker_count) const;
  // Takes the group's triangulated markers as the tracks' new measurements.
  void Update(const Frame3D& frame);

 private:
  struct Track {
    bool live = false;
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_m_per_group = Eigen::Vector3d::Zero();
    uint64_t sequence = 0;  // of the last measurement
  };
  void RelabelView(View* view, const Camera& camera, uint64_t sequence, int marker_count) const;

  MarkerLabellerOptions options_;
  std::vector<Track> tracks_;
};

}  // namespace mocap
