// Markers whose images merged into one blob, used instead of thrown away.
//
// At 640x480 a 25 mm marker 6 m away is a disc ~2 px across: a fifth of what a camera draws
// touches another marker (head, hands, feet). The merged blob's intensity-weighted centroid is
// the weighted mean of the discs' centres, each weighted by its brightness (its area: a sphere
// of the marker's size at its depth); for two discs of equal size it is exactly their midpoint
// (by symmetry), whatever their overlap. So a merged blob is one measurement of where its
// members are together: with the members' own clean views it goes into a joint least-squares
// solution of all of them (Gauss-Newton on the pixel error, each merged residual weighted by
// its noise: the members' centroid noise averaged, plus the model's own error; a merged blob
// beyond 3 sigma is dropped). A marker with too few clean views of its own (hidden in the
// others) is triangulated this way too, from blobs that show it: a blob where another member
// covers it (`hidden_px`) would look the same were it not there, and counts for it only when
// it has two measurements without that blob.
//
// Units: pixels (distorted image), metres (cameras in metres). Frames: world.
// Threading: pure functions. Failure: a cluster that is not determined (a marker with fewer
// than 2 measurements, rays too close to parallel) or whose solution leaves a residual above
// `max_residual_px` is left as the plain triangulation made it.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "common/camera/camera.h"
#include "server/frame3d.h"
#include "server/frame_synchronizer.h"

namespace mocap {

// One blob that several predicted markers fell on (found by the labeller).
struct MergedBlob {
  int camera_slot = -1;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // its centroid, distorted
  std::vector<int> markers;                         // its members (2 or more)
  // Per member: its size (the area of its disc inside the blob x (depth / focal length)^2, m^2, as
  // MarkerLabeller learns it), 0 if unknown (then every member weighs the same).
  std::vector<double> size_m2;
};

struct MergedBlobOptions {
  double max_residual_px = 1.0;  // the triangulation's inlier bound
  double min_noise_px = 0.05;    // floor of the group's clean-centroid noise estimate
  // A merged centroid's error without noise: at 2 px discs 3 px apart the threshold and the
  // anti-aliased fringe give each disc a weight a few percent off its area (measured: median
  // 0.04 px, 90% under 0.15 px on the noise-free CMU walk).
  double model_px = 0.15;
  // A member whose position is known worse than this per pixel of noise is not determined.
  double max_position_std_m_per_px = 0.05;
  // A member moved farther than this from its plain triangulation (or, without one, from its
  // prediction) by the merged blobs: they were not what they were thought to be.
  double max_shift_m = 0.01;
  // A blob counts as a measurement of a member only where no other member projects inside the
  // member's disc or within hidden_px of it (closer, the blob would look much the same without
  // the member). Measured on the CMU walk at 640x480 (discs ~1.1 px in radius), with 0.2 px
  // noise and 20% dropout: 1.0 px left one sample placed from blobs without its marker, 1.5 px
  // none in 8 recordings.
  double hidden_px = 1.5;
  size_t max_cluster_markers = 8;  // bounds the work (a dense cluster is rarely right anyway)
};

// Refines `frame` (a triangulation of `labelled`, whose points carry the labeller's labels)
// with `blobs`. `prediction[m]` is where marker m is expected (the start of the solution for a
// marker that could not be triangulated), nullopt if unknown. Returns how many markers got a
// position they did not have.
int RefineWithMergedBlobs(const Group& labelled, const std::vector<const Camera*>& cameras_by_slot,
                          const std::vector<MergedBlob>& blobs,
                          const std::vector<std::optional<Eigen::Vector3d>>& prediction,
                          Frame3D* frame, const MergedBlobOptions& options = {});

}  // namespace mocap
