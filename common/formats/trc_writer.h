// Writes a MarkerTake as an OpenSim TRC file (the layout of data/takes/markers_walk.trc):
// tab-separated, a 3-line header (PathFileType, the rate/count/units names and values), the
// marker-name row, the X1 Y1 Z1 ... row, a blank line, then one row per frame:
// Frame# (first_frame + i), Time (s, from 0), then x y z per marker in the take's units.
// A missing marker is written as three empty cells, as OpenSim expects.
//
// Failure: an Error naming the path; the file is written atomically (no partial file).
#pragma once

#include <ostream>
#include <string>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

void WriteTrc(std::ostream& out, const MarkerTake& take, const std::string& file_name);
Status WriteTrcFile(const std::string& path, const MarkerTake& take);

}  // namespace mocap
