// `mocap-export TAKE_DIR [--trc F] [--c3d F] [--bvh F] [--csv F] [--calib DIR] [--lowpass HZ]
// [--max-gap N] [--recover] [--units mm|m]`: re-triangulates a recorded take from its journal and
// writes the formats asked for (none asked: take.trc, take.csv, take.c3d, take.bvh in TAKE_DIR).
// --recover: TAKE_DIR may be a take or a --out folder; every unfinished take found is read up to
// its last good record, exported into its folder and marked "recovered" (take.json).
// Rendering (--snapshot FRAME, --view, -o F.png) is the renderer's: RegisterExportSnapshotHook.
// Exit: 0 success, 2 usage error, 1 failure (a message names the folder or file).
#pragma once

#include <functional>
#include <string>

#include "server/export/take_export.h"

namespace mocap {

int RunExportCommand(int argc, char** argv);

// Hook for the renderer (issue 8): when set, mocap-export accepts --snapshot FRAME, --view
// free|CAMERA and -o F.png and calls it with the loaded take; it returns 0 or an exit code.
struct SnapshotRequest {
  int frame = 0;            // 0-based within the take
  std::string view = "free";
  std::string output_png;
};
using ExportSnapshotHook = std::function<int(const LoadedTake&, const SnapshotRequest&)>;
void RegisterExportSnapshotHook(ExportSnapshotHook hook);

}  // namespace mocap
