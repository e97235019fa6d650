#include "server/export/export_command.h"
#include "server/render/export_snapshot.h"

int main(int argc, char** argv) {
  mocap::RegisterRendererSnapshotHook();  // --snapshot FRAME --view V -o F.png
  return mocap::RunExportCommand(argc, argv);
}
