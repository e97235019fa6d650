#include "server/export/export_command.h"

int main(int argc, char** argv) { return mocap::RunExportCommand(argc, argv); }
