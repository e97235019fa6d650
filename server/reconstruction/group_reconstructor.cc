#include "server/reconstruction/group_reconstructor.h"

#include <algorithm>

#include "server/reconstruction/group_triangulation.h"

namespace mocap {

Frame3D GroupReconstructor::Pass(const Group& group,
                                 const std::vector<const Camera*>& cameras_by_slot,
                                 int marker_count, const std::vector<bool>& distrusted) {
  Group labelled = group;
  // The labeller's choices between equal candidates follow the views' order; views come in
  // arrival order and slots in connection order, which change from run to run.
  std::stable_sort(labelled.views.begin(), labelled.views.end(), [](const View& a, const View& b) {
    return a.frame.camera_id < b.frame.camera_id;
  });
  labeller_.Relabel(&labelled, cameras_by_slot, marker_count, distrusted);
  Frame3D frame = TriangulateGroup(labelled, cameras_by_slot, marker_count);
  if (options_.use_merged_blobs) {
    RefineWithMergedBlobs(labelled, cameras_by_slot, labeller_.merged_blobs(),
                          labeller_.Predictions(group.sequence, marker_count), &frame,
                          options_.merged);
  }
  return frame;
}

Frame3D GroupReconstructor::Reconstruct(const Group& group,
                                        const std::vector<const Camera*>& cameras_by_slot,
                                        int marker_count) {
  Frame3D frame = Pass(group, cameras_by_slot, marker_count, {});
  std::vector<bool> measured(frame.markers.size());
  for (size_t m = 0; m < frame.markers.size(); ++m)
    measured[m] = frame.markers[m].position_m.has_value();
  labeller_.ExchangeSwapped(&frame);
  // A track whose measurement cannot be right took another marker's blobs: give them back (the
  // track is searched for like a lost marker) and label the group again.
  if (labeller_.Validate(&frame) > 0 && options_.relabel_after_rejection) {
    std::vector<bool> rejected(frame.markers.size());
    for (size_t m = 0; m < frame.markers.size(); ++m)
      rejected[m] = measured[m] && !frame.markers[m].position_m.has_value();
    frame = Pass(group, cameras_by_slot, marker_count, rejected);
    labeller_.ExchangeSwapped(&frame);
    labeller_.Validate(&frame);
  }
  labeller_.ExchangeMirroredTwins(&frame);
  labeller_.Update(frame);
  for (size_t m = 0; m < frame.markers.size(); ++m)
    if (frame.markers[m].position_m) frame.markers[m].track_segment = labeller_.Segment(m);
  frame.earlier = labeller_.earlier();
  return frame;
}

}  // namespace mocap
