// A take of labelled 3D marker trajectories, as read from (or written to) C3D, TRC or CSV.
//
// Frames are rows; positions[frame][marker] is in `units` in the file's own frame (C3D takes are
// Z up; OpenSim TRC files are often Y up: see `up_axis`). A marker not seen in a frame is NaN in
// all three coordinates: never zero, never a stale value.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "common/camera/camera.h"

namespace mocap {

enum class UpAxis { kZ, kY };

struct MarkerTake {
  std::vector<std::string> marker_names;  // labels without any "subject:" prefix
  double frame_rate_hz = 0;
  LengthUnit units = LengthUnit::kMillimetre;
  UpAxis up_axis = UpAxis::kZ;
  int first_frame = 1;  // number of the first frame in the source file (1-based, as C3D/TRC)
  std::vector<std::vector<Eigen::Vector3d>> positions;  // [frame][marker]; NaN = missing

  int frame_count() const { return static_cast<int>(positions.size()); }
  int marker_count() const { return static_cast<int>(marker_names.size()); }
  bool IsVisible(int frame, int marker) const {
    return std::isfinite(positions[frame][marker].x());
  }
  static Eigen::Vector3d Missing() { return Eigen::Vector3d::Constant(std::nan("")); }
};

}  // namespace mocap
