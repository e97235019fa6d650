#include "client/face/face_command.h"

int main(int argc, char** argv) { return mocap::RunFaceCommand(argc, argv); }
