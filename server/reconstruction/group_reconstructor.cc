#include "server/reconstruction/group_reconstructor.h"

#include "server/reconstruction/group_triangulation.h"

namespace mocap {

Frame3D GroupReconstructor::Reconstruct(const Group& group,
                                        const std::vector<const Camera*>& cameras_by_slot,
                                        int marker_count) {
  Group labelled = group;
  labeller_.Relabel(&labelled, cameras_by_slot, marker_count);
  Frame3D frame = TriangulateGroup(labelled, cameras_by_slot, marker_count);
  if (options_.use_merged_blobs) {
    RefineWithMergedBlobs(labelled, cameras_by_slot, labeller_.merged_blobs(),
                          labeller_.Predictions(group.sequence, marker_count), &frame,
                          options_.merged);
  }
  labeller_.Validate(&frame);
  labeller_.Update(frame);
  return frame;
}

}  // namespace mocap
