// Two-view triangulations of one group's points, each computed at most once, with a cheap
// epipolar test before the DLT.
//
// The lost-marker search (marker_labeller_reacquire.cc) triangulates pairs of candidate points
// of two cameras for every lost marker: the lost markers' candidates overlap, and most pairs are
// two different markers. Here a pair is first tested against the two cameras' epipolar
// geometry: its Sampson distance (the first-order distance of the pair to the nearest pair that
// fits the geometry exactly, in pixels of the camera with the smaller focal length) is, to first
// order, sqrt(2) times the smallest rms reprojection error any triangulation of the pair
// can have, so a pair beyond kEpipolarMargin x sqrt(2) x max_rms_px is rejected without a DLT. The
// margin covers the first-order approximation and lens distortion (the test is made on undistorted
// normalized coordinates). The others are triangulated (TriangulateDlt) and kept if their rms
// reprojection error is within max_rms_px.
//
// Units: pixels (distorted, as measured); points in the cameras' units. Valid for one group: the
// views' points must not change while it is used. Failure: nullopt (rejected, or TriangulateDlt
// failed).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/camera/camera.h"
#include "common/protocol/messages.h"

namespace mocap {

class PairTriangulations {
 public:
  // Measured on BM_ReconstructAfterGap/5 (1672 pairs triangulated): the DLT's rms error was
  // 0.99-1.07 times Sampson / sqrt(2). 1.5 leaves room for a lens whose distortion changes the
  // pixel scale by up to a third across the image.
  static constexpr double kEpipolarMargin = 1.5;

  struct ViewPoints {
    const Camera* camera;
    const std::vector<protocol::Point2D>* points;
  };
  PairTriangulations(std::vector<ViewPoints> views, double max_rms_px);

  // Point `pa` of view `a` and point `pb` of view `b` (a != b), triangulated.
  std::optional<Eigen::Vector3d> Get(size_t a, int pa, size_t b, int pb);

  uint64_t dlt_count() const { return dlt_count_; }  // DLTs actually computed, for tests

 private:
  enum class State : uint8_t { kUnknown, kRejected, kAccepted };
  struct Entry {
    State state = State::kUnknown;
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
  };
  struct Pair {
    bool ready = false;
    Eigen::Matrix3d essential_b_from_a = Eigen::Matrix3d::Zero();  // xb' E xa = 0
    double focal_px = 0;
    std::vector<std::vector<Entry>> entries;  // [pa][pb], a row made on its first use
  };
  const std::optional<Eigen::Vector2d>& Normalized(size_t v, int p);
  Pair& PairOf(size_t a, size_t b);

  std::vector<ViewPoints> views_;
  double max_rms_px_;
  std::vector<std::vector<std::optional<Eigen::Vector2d>>> normalized_;  // per view, per point
  std::vector<std::vector<bool>> normalized_done_;
  std::vector<Pair> pairs_;  // a * views + b, a < b
  uint64_t dlt_count_ = 0;
};

}  // namespace mocap
