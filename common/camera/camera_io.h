// Camera files: OpenCV FileStorage YAML with the keys
//   image_width, image_height (int, pixels), camera_matrix (3x3), distortion_coefficients (5x1,
//   k1 k2 p1 p2 k3; 4, 5 or more entries accepted, extra ones must be zero), rotation (3x3, world
//   to camera), translation (3x1, world to camera, in `units`), units ("m" or "mm", default "m"),
//   rms (optional, px).
// A rig is a folder of such files, NAME.yaml each; the camera's name is the file stem.
//
// Failure: every reader returns an Error naming the file (or "<string>") and the key.
// Writers write to a temporary file and rename it, so no partial file is left behind.
#pragma once

#include <string>
#include <vector>

#include "common/camera/camera.h"
#include "common/util/status.h"

namespace mocap {

struct NamedCamera {
  std::string name;
  Camera camera;
};

StatusOr<Camera> ReadCameraFile(const std::string& path);
// `source_name` is used in error messages in place of a file name.
StatusOr<Camera> ReadCameraFromString(const std::string& yaml, const std::string& source_name);

std::string CameraToYamlString(const Camera& camera);
Status WriteCameraFile(const std::string& path, const Camera& camera);

// Reads every *.yaml / *.yml file of `dir`, sorted by name. Fails if there is none.
StatusOr<std::vector<NamedCamera>> ReadRig(const std::string& dir);
// "rig/cam0.yaml" -> "cam0".
std::string CameraNameFromPath(const std::string& path);

// Checks ranges: positive image size and focal lengths, a rotation matrix (orthonormal, det +1),
// finite numbers. Returns an Error naming `source_name` and what is wrong.
Status ValidateCamera(const Camera& camera, const std::string& source_name);

}  // namespace mocap
