// The interactive mode of mocap-face, as in the original system: window "Original" (the camera
// image with each marker's box and name) and window "Trackbar" (saturation and value sliders of
// the colour mask). Keys: 1 calibration (marker selection), 2 start capture, 3 stop capture and
// save the take (then back to calibration), H show/hide the help, Esc quit (a take being captured
// is saved first). The markers of --markers, when given, are selected on the first frame. Mouse,
// in calibration only: left click selects a marker there (named nose when it is the first, else
// marker_N), right click removes the nearest. The end of the source saves a take being captured
// and quits.
// Threading: the calling (main) thread owns the windows.
// Failure: returns 1 with a message when the source cannot be opened, or a take cannot be saved.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "client/face/face_markers.h"
#include "client/face/one_euro.h"

namespace mocap {

struct FaceWindowOptions {
  std::string source, out_dir;
  std::vector<FaceMarker> names;  // from --markers: selected on the first frame
  double scale = 1, fps = 0;
  long frames = 0;
  std::optional<OneEuroOptions> smooth;
};

int RunFaceWindow(const FaceWindowOptions& options);

}  // namespace mocap
