// Writes a whole file or nothing: the bytes go to "<path>.tmp.<pid>", are flushed, then the
// temporary file is renamed over `path`. On failure the temporary file is removed and the Error
// names the path and the system's reason.
#pragma once

#include <string>

#include "common/util/status.h"

namespace mocap {

Status WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace mocap
