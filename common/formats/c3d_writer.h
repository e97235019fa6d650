// Writes a MarkerTake as a C3D file (https://www.c3d.org): Intel processor type, float storage.
//
// Layout: block 1 the header (parameter block 2, point count, first/last frame, gap 10, scale,
// DATA_START block, rate); block 2.. the parameter section with the groups
//   POINT: USED, SCALE (negative: float), RATE, DATA_START, FRAMES, UNITS ("mm" or "m"),
//          LABELS (+ LABELS2, ... beyond 255 markers), DESCRIPTIONS, X_SCREEN "+X", Y_SCREEN "+Z"
//   ANALOG: USED 0, RATE;  TRIAL: ACTUAL_START_FIELD, ACTUAL_END_FIELD (frame numbers beyond the
//   16-bit header fields);
// then one frame after another, x y z residual per marker as IEEE floats. A missing marker is
// (0, 0, 0) with residual -1; a measured one has residual 1 x |SCALE| (we have no 3D residual);
// a sample marked `interpolated` (gap filling) has residual 0, the C3D convention for a point
// that was not measured but derived.
//
// Units and frames: positions in take.units, in the take's frame (Z up for our takes).
// Labels are at most 32 characters (longer ones are cut); frames at most 2^31.
// Failure: WriteC3dFile returns an Error naming the path; the file is written atomically.
#pragma once

#include <string>
#include <vector>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

struct C3dWriteOptions {
  // [frame][marker] true where the sample was filled in, not measured; empty: none.
  std::vector<std::vector<bool>> interpolated;
};

std::string C3dBytes(const MarkerTake& take, const C3dWriteOptions& options = {});
Status WriteC3dFile(const std::string& path, const MarkerTake& take,
                    const C3dWriteOptions& options = {});

}  // namespace mocap
