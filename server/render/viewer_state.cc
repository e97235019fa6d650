#include "server/render/viewer_state.h"

#include <cctype>

namespace mocap {

ViewerCommand ViewerState::OnKey(int key, int camera_count) {
  switch (key < 128 ? std::toupper(key) : key) {
    case '1':
      init_mode = !init_mode;
      return ViewerCommand::kToggleInitMode;
    case '2':
      return ViewerCommand::kStartRecording;
    case '3':
      return ViewerCommand::kStopAndExport;
    case 'C':
      // free -> camera 0 -> camera 1 -> ... -> free
      view.camera_index = view.camera_index + 1 >= camera_count ? -1 : view.camera_index + 1;
      return ViewerCommand::kNone;
    case 'N':
      show_names = !show_names;
      return ViewerCommand::kNone;
    case 'H':
      show_help = !show_help;
      return ViewerCommand::kNone;
    case kEscapeKey:
      return ViewerCommand::kQuit;
    default:
      return ViewerCommand::kNone;
  }
}

}  // namespace mocap
