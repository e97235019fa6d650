#include "client/client_command.h"

int main(int argc, char** argv) { return mocap::RunClientCommand(argc, argv); }
