// Reads the CSV written by csv_writer.h back into a MarkerTake (for round trips and tools):
// header "frame,time_s,<name>_x_<unit>,<name>_y_<unit>,<name>_z_<unit>,...", unit mm or m, then
// one row per frame; three empty cells are a missing marker (NaN).
//
// The frame rate is taken from the time column (1 / (t[1] - t[0])), 0 with fewer than 2 rows;
// first_frame from the first row. Limits: at most kMaxMarkers markers and 10 million rows.
// Threading: pure; reentrant. Failure: an Error naming the source and the line.
#pragma once

#include <istream>
#include <string>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

StatusOr<MarkerTake> ReadCsv(std::istream& in, const std::string& source_name);
StatusOr<MarkerTake> ReadCsvFile(const std::string& path);

}  // namespace mocap
