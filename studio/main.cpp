#include "studio/studio_command.h"

int main(int argc, char** argv) { return mocap::RunStudioCommand(argc, argv); }
