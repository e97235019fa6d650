// Keeps every group's Frame3D of a recording and turns them into a MarkerTake at the end
// (DIR/take.trc and DIR/take.csv; issue 9 replaces this with a journalled take).
//
// Rows: seq sync: one row per sequence number from the first to the last group seen;
// time sync: one row per frame period from the first group's time (round((t - t0) / period)).
// A marker missing in a row is NaN; a row no group landed in is all NaN. first_frame is the
// first sequence + 1 (seq sync) or 1 (time sync). Positions are converted from metres to `units`.
// Threading: bound to one thread (the pipeline); BuildTake after the last Add.
#pragma once

#include <string>
#include <vector>

#include "common/formats/marker_take.h"
#include "common/util/status.h"
#include "server/frame3d.h"
#include "server/frame_synchronizer.h"

namespace mocap {

class TakeRecorder {
 public:
  void Add(const Frame3D& frame) { frames_.push_back(frame); }
  size_t size() const { return frames_.size(); }

  MarkerTake BuildTake(const std::vector<std::string>& marker_names, double frame_rate_hz,
                       SyncMode mode, LengthUnit units) const;

 private:
  std::vector<Frame3D> frames_;
};

// Writes DIR/take.<ext> for each of `exports` ("trc", "csv"; others are refused), creating DIR.
Status WriteTake(const std::string& dir, const MarkerTake& take,
                 const std::vector<std::string>& exports);

}  // namespace mocap
