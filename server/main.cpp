#include "server/server_command.h"

int main(int argc, char** argv) { return mocap::RunServerCommand(argc, argv); }
