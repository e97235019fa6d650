// `mocap-export TAKE --snapshot FRAME [--view free|CAMERA] -o F.png`: the renderer's side of the
// export command's snapshot hook (server/export/export_command.h). The frame (0-based within
// the take) comes from the loaded (and filtered) take; the cameras are the calibrations
// journalled in the take (the latest record of each camera).
// Threading: call RegisterRendererSnapshotHook once from main() before RunExportCommand.
// Failure: the hook prints "mocap-export: <reason>" (unknown view with the camera names, frame out
// of range, unwritable file) and returns 1.
#pragma once

namespace mocap {

void RegisterRendererSnapshotHook();

}  // namespace mocap
