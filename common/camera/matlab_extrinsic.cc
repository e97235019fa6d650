#include "common/camera/matlab_extrinsic.h"

#include <array>
#include <cmath>
#include <fstream>

#include "common/camera/camera_io.h"

namespace mocap {
namespace {

std::string Trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r\n");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r\n");
  return s.substr(begin, end - begin + 1);
}

// Parses one whole token as a double; false if anything is left over or it is not finite.
bool ParseDouble(const std::string& token, double* value) {
  if (token.empty()) return false;
  size_t used = 0;
  try {
    *value = std::stod(token, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == token.size() && std::isfinite(*value);
}

}  // namespace

StatusOr<Camera> ParseMatlabExtrinsic(std::istream& in, const std::string& source,
                                      int image_width, int image_height) {
  constexpr int kCount = 16;
  constexpr size_t kMaxLineLength = 256;
  std::array<double, kCount> v{};
  int count = 0;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    const std::string where = source + ":" + std::to_string(line_no) + ": ";
    if (line.size() > kMaxLineLength) return Error{where + "line too long"};
    std::string text = Trim(line);
    if (text.empty()) continue;
    const auto colon = text.find(':');
    if (colon != std::string::npos) {
      double index = -1;
      if (!ParseDouble(Trim(text.substr(0, colon)), &index) || index != count)
        return Error{where + "expected prefix " + std::to_string(count) + ":"};
      text = Trim(text.substr(colon + 1));
    }
    if (count == kCount) return Error{where + "more than 16 numbers"};
    if (!ParseDouble(text, &v[count])) return Error{where + "not a number: '" + text + "'"};
    ++count;
  }
  if (count != kCount)
    return Error{source + ": expected 16 numbers, found " + std::to_string(count)};

  Camera cam;
  cam.image_width = image_width;
  cam.image_height = image_height;
  cam.units = LengthUnit::kMillimetre;
  cam.translation_cam_from_world = {v[0], v[1], v[2]};
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) cam.rotation_cam_from_world(r, c) = v[3 + 3 * c + r];
  cam.intrinsics = {v[12], v[14], v[13], v[15], 0.0};
  // The toolbox prints 6 significant digits: re-orthonormalize what rounding left.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cam.rotation_cam_from_world,
                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d nearest = svd.matrixU() * svd.matrixV().transpose();
  if ((nearest - cam.rotation_cam_from_world).norm() > 1e-3 || nearest.determinant() < 0)
    return Error{source + ": numbers 3-11 are not a rotation matrix"};
  cam.rotation_cam_from_world = nearest;
  if (image_width <= 0 || image_height <= 0)
    return Error{source + ": image size must be given (e.g. --image-size 320x240)"};
  Status valid = ValidateCamera(cam, source);
  if (!valid) return Error{valid.error()};
  return cam;
}

StatusOr<Camera> ReadMatlabExtrinsicFile(const std::string& path, int image_width,
                                         int image_height) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open"};
  return ParseMatlabExtrinsic(in, path, image_width, image_height);
}

}  // namespace mocap
