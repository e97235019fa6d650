#include "calib/calib_command.h"

int main(int argc, char** argv) { return mocap::RunCalibCommand(argc, argv); }
