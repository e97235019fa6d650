// Reader of `Extrinsic.txt`, the export of the MATLAB Camera Calibration Toolbox used by the
// original system: 16 numbers, one per line, each optionally prefixed "N:" (N = 0..15):
//   0-2   Tc_ext, translation world to camera (millimetres)
//   3-11  Rc_ext, rotation world to camera, stored column by column
//   12-15 fc_x, cc_x, fc_y, cc_y (pixels)
// The file carries no image size and no distortion: the size is a parameter, distortion is zero.
//
// Failure: an Error naming the source and the line (a missing or extra number, text that is not
// a number, a prefix out of order, a matrix that is not a rotation).
#pragma once

#include <istream>
#include <string>

#include "common/camera/camera.h"
#include "common/util/status.h"

namespace mocap {

StatusOr<Camera> ParseMatlabExtrinsic(std::istream& in, const std::string& source_name,
                                      int image_width, int image_height);
StatusOr<Camera> ReadMatlabExtrinsicFile(const std::string& path, int image_width,
                                         int image_height);

}  // namespace mocap
