// A marker set's pose (MarkerSet::pose_m) taken from one frame of a labelled take: how a studio
// gives the server its actor's bone lengths (a static trial, exported as C3D or TRC) before
// a take is labelled automatically.
//
// Units: the take in world metres (TakeToWorldMetres). Frames: 0-based; negative counts from
// the end (-1: the last). Failure: an Error naming the frame when it is out of range or when
// fewer than two of the set's markers are visible in it; markers the take lacks or hides there
// are left out of the pose.
#pragma once

#include "common/formats/marker_take.h"
#include "common/markers/marker_set.h"
#include "common/util/status.h"

namespace mocap::studio {

StatusOr<MarkerSet> WithPoseFromTake(const MarkerSet& set, const MarkerTake& take_in_world,
                                     int frame);

}  // namespace mocap::studio
