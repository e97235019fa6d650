// Turns one synchronized group of 2D views into a Frame3D: every labelled marker seen by two or
// more calibrated cameras is triangulated with TriangulateRobust (undistorted N-view DLT,
// outlier views rejected by RANSAC over view pairs, Gauss-Newton refinement); camera_slots
// lists the inlier views only. Two views that disagree leave the marker missing.
//
// Units: cameras in metres (the server converts them on receipt), so positions are in metres.
// A camera that saw the same label twice contributes its first point only; labels outside
// [0, marker_count) and unlabelled points are ignored.
// Threading: pure function, reentrant. Failure: a marker that cannot be triangulated is missing.
#pragma once

#include <vector>

#include "common/camera/camera.h"
#include "server/frame3d.h"
#include "server/frame_synchronizer.h"

namespace mocap {

// `cameras_by_slot[slot]` is the calibration of the camera in that slot (nullptr: unknown).
Frame3D TriangulateGroup(const Group& group, const std::vector<const Camera*>& cameras_by_slot,
                         int marker_count);

}  // namespace mocap
