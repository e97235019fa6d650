// One synchronized group's result: every labelled marker's 3D position, or missing.
//
// Units and frames: positions in metres in the world frame of the calibrations (Z up); times in
// ns on the server's steady clock; reprojection errors in pixels (distorted image).
// Threading: a plain value; the server publishes it as std::shared_ptr<const Frame3D>, so readers
// on any thread (the renderer) may hold it as long as they like.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace mocap {

struct Marker3D {
  std::optional<Eigen::Vector3d> position_m;  // nullopt: missing (seen by < 2 cameras or failed)
  double rms_reprojection_px = 0;
  std::vector<int> camera_slots;  // the server's camera slots whose views were used
  // The labeller's track segment (MarkerLabeller::Segment): the same number while one track
  // follows the marker; 0: unknown.
  uint32_t track_segment = 0;
};

// A marker's position in an earlier group, known only now: the labeller named it after
// following its unlabelled points over several groups (marker_labeller.h, name_by_bones), and
// those points were its own. Recorded takes fill them in on export; live output cannot go back.
struct EarlierMeasurement {
  uint64_t sequence = 0;  // of the earlier group
  int marker = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

struct Frame3D {
  // seq sync: the group's sequence number; time sync: the sequence of the group's first view.
  uint64_t sequence = 0;
  int64_t t_ns = 0;               // capture time of the group's earliest view (server clock)
  int64_t last_view_t_ns = 0;     // capture time (server clock) of its latest view
  int64_t available_t_ns = 0;     // when this result was ready (server clock)
  int views = 0;                  // cameras that contributed a view
  std::vector<Marker3D> markers;  // indexed like the marker set
  // Markers named in this group, measured in groups before it.
  std::vector<EarlierMeasurement> earlier;

  int triangulated() const {
    int n = 0;
    for (const Marker3D& m : markers) n += m.position_m.has_value();
    return n;
  }
};

}  // namespace mocap
