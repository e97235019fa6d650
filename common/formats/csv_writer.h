// Writes a MarkerTake as CSV: a header "frame,time_s,<name>_x_<unit>,<name>_y_<unit>,<name>_z_<unit>,..."
// (unit "mm" or "m"), then one row per frame: frame number (first_frame + i, as in TRC), time in
// seconds from the first frame, then x,y,z per marker. A missing marker is three empty cells.
//
// Failure: an Error naming the path; the file is written atomically (no partial file).
#pragma once

#include <ostream>
#include <string>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

void WriteCsv(std::ostream& out, const MarkerTake& take);
Status WriteCsvFile(const std::string& path, const MarkerTake& take);

}  // namespace mocap
