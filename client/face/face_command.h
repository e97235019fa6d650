// Entry point of `mocap-face`: facial performance capture with one webcam and coloured markers.
// Headless: --source URI --markers FILE.yaml --headless [--frames N] --out DIR [--scale S]
// [--fps F] tracks until the end of the source (or N frames) and saves DIR/take_NNN.{bvh,csv}.
// Without --headless it needs a display (the interactive windows); with none it fails with a
// message suggesting --headless.
// Returns the exit code: 0 success, 2 usage error, 1 any other failure (message on stderr).
#pragma once

namespace mocap {

int RunFaceCommand(int argc, char** argv);

}  // namespace mocap
