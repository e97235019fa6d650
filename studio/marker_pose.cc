#include "studio/marker_pose.h"

#include <string>

namespace mocap::studio {

StatusOr<MarkerSet> WithPoseFromTake(const MarkerSet& set, const MarkerTake& take_in_world,
                                     int frame) {
  const int frames = take_in_world.frame_count();
  const int index = frame < 0 ? frames + frame : frame;
  if (index < 0 || index >= frames)
    return Error{"frame " + std::to_string(frame) + " is not in the take (" +
                 std::to_string(frames) + " frames)"};
  MarkerSet posed = set;
  posed.pose_m.assign(set.names.size(), std::nullopt);
  int visible = 0;
  for (int t = 0; t < take_in_world.marker_count(); ++t) {
    const int m = set.IndexOf(take_in_world.marker_names[t]);
    if (m < 0 || !take_in_world.IsVisible(index, t)) continue;
    posed.pose_m[m] = take_in_world.positions[index][t];
    ++visible;
  }
  if (visible < 2)
    return Error{"frame " + std::to_string(index) + ": " + std::to_string(visible) +
                 " of the marker set's markers visible, at least 2 are needed for a pose"};
  return posed;
}

}  // namespace mocap::studio
