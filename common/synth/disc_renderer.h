// Anti-aliased marker discs for the synthetic camera, the studio's evaluation (which blobs a
// camera saw apart) and tracker tests and benchmarks.
//
// Units and frames: pixels, origin at the centre of the top-left pixel, x right, y down (as in
// common/camera/camera.h); pixel (c, r) covers [c - 0.5, c + 0.5] x [r - 0.5, r + 0.5].
// Threading: pure functions on the caller's image; reentrant.
// Failure: a disc partly or wholly outside the image is clipped (nothing drawn outside); a
// non-positive or non-finite radius or centre draws nothing. `image` must be CV_8UC1 (checked).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace mocap {

// Adds a white disc to `image`: each pixel gains 255 * (fraction of its supersample x supersample
// sub-pixel grid whose sample points lie inside the disc), rounded, saturating at 255. Only the
// disc's bounding box is touched. `supersample` is clamped to [1, 64].
void RenderDisc(cv::Mat* image, const Eigen::Vector2d& centre_px, double radius_px,
                int supersample = 8);

}  // namespace mocap
