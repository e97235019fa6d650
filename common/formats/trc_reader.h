// Reader of TRC marker files (the OpenSim / Motion Analysis tab-separated layout):
//
//   PathFileType  4  (X/Y/Z)  NAME
//   DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  ...
//   100.0     100.0       238        41          mm     ...
//   Frame#  Time  R.Shoulder      L.Shoulder   ...      (each name followed by two empty cells)
//           X1  Y1  Z1  X2  Y2  Z2 ...
//   <blank line>
//   1  0.000  -652.630  1529.542  -94.520 ...
//
// The rows are trusted, not the header's NumFrames; the marker names row sets the columns (and
// must agree with NumMarkers when that is given). An empty (or non-numeric "NaN") cell makes that
// marker missing in that row: NaN in all three coordinates. Lines may end in CRLF.
//
// Units and frames: positions as in the file, in take.units (Units: mm or m); the file's own
// axes are kept, and take.up_axis = kY (OpenSim TRC files are Y up). take.first_frame is the
// Frame# of the first row.
// Limits: lines of at most kMaxTrcLineBytes, at most kMaxMarkers markers and kMaxTrcFrames rows.
// Threading: pure functions; reentrant.
// Failure: an Error naming the source, the line number and what is wrong.
#pragma once

#include <cstddef>
#include <istream>
#include <string>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

constexpr std::size_t kMaxTrcLineBytes = 1 << 20;
constexpr int kMaxTrcFrames = 10'000'000;

StatusOr<MarkerTake> ReadTrc(std::istream& in, const std::string& source_name);
StatusOr<MarkerTake> ReadTrcFile(const std::string& path);

}  // namespace mocap
