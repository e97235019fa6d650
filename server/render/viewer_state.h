// The live window's interactive state and its key bindings, kept apart from GLFW so that the
// bindings are plain, testable code:
//   1 marker initialization mode, 2 start recording, 3 stop and export, C cycle views (free,
//   then each calibrated camera), N names on/off, H help overlay, Esc quit.
// Keys are given as characters ('1', 'c' or 'C', ..., 27 for Esc).
// Threading: bound to the main (rendering) thread.
#pragma once

#include "server/render/view.h"

namespace mocap {

// What a key asks of the server (the rest is handled by the state itself).
enum class ViewerCommand { kNone, kToggleInitMode, kStartRecording, kStopAndExport, kQuit };

constexpr int kEscapeKey = 27;

struct ViewerState {
  RenderView view;
  bool show_names = false;
  bool show_help = false;
  bool init_mode = false;

  ViewerCommand OnKey(int key, int camera_count);
};

}  // namespace mocap
