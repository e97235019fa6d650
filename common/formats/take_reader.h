// Reads a recorded take from a file, choosing the reader by the extension (case-insensitive):
// .c3d -> ReadC3dFile, .trc -> ReadTrcFile (see c3d_reader.h and trc_reader.h for units,
// frames and limits).
// Threading: reentrant.
// Failure: an Error naming the file (unknown extension, cannot open, or the reader's error).
#pragma once

#include <string>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

StatusOr<MarkerTake> ReadTakeFile(const std::string& path);

}  // namespace mocap
