// One synchronized group of 2D views to one Frame3D, the same way live (pipeline) and offline
// (export from the journal): the labeller names every camera's blobs from the 3D tracks
// (marker_labeller.h), every marker is triangulated from its clean views (group_triangulation.h),
// merged blobs refine the markers they hide (merged_blobs.h), two markers measured on each
// other's blobs are exchanged (MarkerLabeller::ExchangeSwapped), impossible results are dropped
// (MarkerLabeller::Validate), and the result updates the tracks. When Validate dropped a marker,
// the group is labelled once more with that marker's track treated as lost, so that the blobs it
// had wrongly claimed can go to their own markers. The views are taken in the order of their
// cameras' ids (Frame2D::camera_id), not of arrival or slot, so that a journal gives the same
// result whichever order its clients connected in.
//
// Units: metres, pixels. Threading: one thread at a time (it keeps the tracks). Failure: a
// marker that cannot be reconstructed is missing in the result.
#pragma once

#include <vector>

#include "common/camera/camera.h"
#include "common/markers/marker_set.h"
#include "server/frame3d.h"
#include "server/frame_synchronizer.h"
#include "server/reconstruction/marker_labeller.h"

namespace mocap {

struct GroupReconstructorOptions {
  MarkerLabellerOptions labeller;
  MergedBlobOptions merged;
  bool use_merged_blobs = true;
  bool relabel_after_rejection = true;
};

class GroupReconstructor {
 public:
  explicit GroupReconstructor(GroupReconstructorOptions options = {})
      : options_(options), labeller_(options.labeller) {}

  // The marker set's bones, left/right pairs and pose, for the labeller.
  void SetMarkerSet(const MarkerSet& set) {
    labeller_.SetBones(set.bones);
    labeller_.SetMirrors(MirrorMarkers(set));
    labeller_.SetPose(set.pose_m);
  }
  // Starts knowing what a first pass over the same take learnt (MarkerLabeller::PrimeFrom).
  void PrimeFrom(const GroupReconstructor& first_pass) {
    labeller_.PrimeFrom(first_pass.labeller_);
  }
  // The same take played backwards (MarkerLabeller::StartReversed).
  void StartReversed(const GroupReconstructor& forward, uint64_t mirror_sequence) {
    labeller_.StartReversed(forward.labeller_, mirror_sequence);
  }
  // `cameras_by_slot[slot]`: the calibration of that slot (nullptr: unknown), in metres.
  Frame3D Reconstruct(const Group& group, const std::vector<const Camera*>& cameras_by_slot,
                      int marker_count);

 private:
  Frame3D Pass(const Group& group, const std::vector<const Camera*>& cameras_by_slot,
               int marker_count, const std::vector<bool>& distrusted);

  GroupReconstructorOptions options_;
  MarkerLabeller labeller_;
};

}  // namespace mocap
