// The --gui initialization window of mocap-client (OpenCV highgui; needs a display).
//
// Two windows: the live image with the markers drawn over it, and the thresholded image. Drag a
// marquee around a marker, then type its name (Tab cycles through the server's or the take's
// names), Enter to confirm, Esc to cancel; right-click removes the nearest marker. Keys: 1
// initialize the tracker with the named markers, 2 start streaming, 3 stop streaming, H help
// overlay, Esc quit (finishing the stream when one was started).
//
// Threading: runs on the calling (main) thread, as highgui requires.
// Failure: without a display (DISPLAY unset) it returns 1 with a message instead of aborting.
#pragma once

#include "client/app/client_app.h"

namespace mocap {

// Runs until Esc, the end of the source, or SIGINT/SIGTERM; returns the exit code.
int RunInitWindow(ClientContext* context, Frame first);

}  // namespace mocap
