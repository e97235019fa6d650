// Entry point of `mocap-studio`, the synthetic studio's tools: `take-info` (what a take holds and
// where a rig should look) and `evaluate` (a reconstructed take against its ground truth).
// Returns the exit code: 0 ok, 1 failure or sanity bound exceeded, 2 usage error.
#pragma once

namespace mocap {

int RunStudioCommand(int argc, char** argv);

}  // namespace mocap
