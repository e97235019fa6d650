#include "common/camera/camera_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "common/util/atomic_file.h"
#include "common/util/yaml_guard.h"

namespace mocap {
namespace {

Error KeyError(const std::string& source, const std::string& key, const std::string& what) {
  return Error{source + ": key '" + key + "': " + what};
}

// Reads a rows x cols matrix of numbers; cols may be 1 for vectors stored as 1xN or Nx1.
StatusOr<cv::Mat> ReadMatrix(const cv::FileNode& root, const std::string& source,
                             const std::string& key) {
  const cv::FileNode node = root[key];
  if (node.empty()) return KeyError(source, key, "missing");
  // Sizes checked before OpenCV allocates: a corrupt `rows` would ask it for gigabytes.
  constexpr int kMaxMatrixSide = 16;
  if (!node.isMap()) return KeyError(source, key, "not a matrix (expected !!opencv-matrix)");
  const cv::FileNode rows = node["rows"], cols = node["cols"], data = node["data"];
  if (!rows.isInt() || !cols.isInt()) return KeyError(source, key, "rows/cols are not integers");
  const int r = static_cast<int>(rows), c = static_cast<int>(cols);
  if (r < 0 || c < 0 || r > kMaxMatrixSide || c > kMaxMatrixSide)
    return KeyError(source, key,
                    std::to_string(r) + "x" + std::to_string(c) + " is not a camera matrix size");
  if (!data.isSeq() || static_cast<int>(data.size()) != r * c)
    return KeyError(source, key, "data does not hold rows x cols numbers");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception&) {
    return KeyError(source, key, "not a matrix");
  } catch (const std::exception&) {  // OpenCV's parser also throws std::length_error & co.
    return KeyError(source, key, "not a matrix");
  }
  if (m.empty()) return KeyError(source, key, "not a matrix (expected !!opencv-matrix)");
  m.convertTo(m, CV_64F);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      if (!std::isfinite(m.at<double>(r, c))) return KeyError(source, key, "non-finite entry");
  return m;
}

StatusOr<int> ReadPositiveInt(const cv::FileNode& root, const std::string& source,
                              const std::string& key) {
  const cv::FileNode node = root[key];
  if (node.empty()) return KeyError(source, key, "missing");
  if (!node.isInt()) return KeyError(source, key, "expected an integer");
  const int value = static_cast<int>(node);
  if (value <= 0 || value > 100000) return KeyError(source, key, "out of range (1..100000)");
  return value;
}

StatusOr<Camera> ParseCamera(const cv::FileStorage& fs, const std::string& source) {
  const cv::FileNode root = fs.root();
  if (!root.isMap()) return Error{source + ": not a YAML map of camera keys"};
  Camera cam;
  auto width = ReadPositiveInt(root, source, "image_width");
  if (!width) return Error{width.error()};
  auto height = ReadPositiveInt(root, source, "image_height");
  if (!height) return Error{height.error()};
  cam.image_width = *width;
  cam.image_height = *height;

  auto k = ReadMatrix(root, source, "camera_matrix");
  if (!k) return Error{k.error()};
  if (k->rows != 3 || k->cols != 3) return KeyError(source, "camera_matrix", "expected 3x3");
  const cv::Mat& km = *k;
  cam.intrinsics = {km.at<double>(0, 0), km.at<double>(1, 1), km.at<double>(0, 2),
                    km.at<double>(1, 2), km.at<double>(0, 1)};

  auto dist = ReadMatrix(root, source, "distortion_coefficients");
  if (!dist) return Error{dist.error()};
  const cv::Mat d = dist->reshape(1, static_cast<int>(dist->total()));
  if (d.rows < 4) return KeyError(source, "distortion_coefficients", "expected 5 numbers");
  for (int i = 5; i < d.rows; ++i)
    if (d.at<double>(i) != 0)
      return KeyError(source, "distortion_coefficients", "only k1 k2 p1 p2 k3 are supported");
  cam.distortion = {d.at<double>(0), d.at<double>(1), d.at<double>(2), d.at<double>(3),
                    d.rows >= 5 ? d.at<double>(4) : 0.0};

  auto rot = ReadMatrix(root, source, "rotation");
  if (!rot) return Error{rot.error()};
  if (rot->rows != 3 || rot->cols != 3) return KeyError(source, "rotation", "expected 3x3");
  auto trans = ReadMatrix(root, source, "translation");
  if (!trans) return Error{trans.error()};
  if (trans->total() != 3) return KeyError(source, "translation", "expected 3x1");
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) cam.rotation_cam_from_world(r, c) = rot->at<double>(r, c);
    cam.translation_cam_from_world[r] = trans->reshape(1, 3).at<double>(r);
  }

  const cv::FileNode units = root["units"];
  if (!units.empty()) {
    if (!units.isString()) return KeyError(source, "units", "expected \"m\" or \"mm\"");
    const auto unit = ParseLengthUnit(static_cast<std::string>(units));
    if (!unit) return KeyError(source, "units", "expected \"m\" or \"mm\"");
    cam.units = *unit;
  }
  const cv::FileNode rms = root["rms"];
  if (!rms.empty()) {
    if (!rms.isReal() && !rms.isInt()) return KeyError(source, "rms", "expected a number");
    cam.rms_px = static_cast<double>(rms);
  }
  Status valid = ValidateCamera(cam, source);
  if (!valid) return Error{valid.error()};
  return cam;
}

}  // namespace

Status ValidateCamera(const Camera& cam, const std::string& source) {
  const Intrinsics& in = cam.intrinsics;
  if (!(in.fx > 0) || !(in.fy > 0) || !std::isfinite(in.fx) || !std::isfinite(in.fy))
    return KeyError(source, "camera_matrix", "focal lengths must be positive");
  const Eigen::Matrix3d& r = cam.rotation_cam_from_world;
  if (!r.allFinite() || (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 ||
      r.determinant() < 0)
    return KeyError(source, "rotation", "not a rotation matrix (orthonormal, det +1)");
  if (!cam.translation_cam_from_world.allFinite())
    return KeyError(source, "translation", "non-finite entry");
  return OkStatus();
}

StatusOr<Camera> ReadCameraFile(const std::string& path) {
  auto text = ReadYamlFile(path, "a camera file");
  if (!text) return Error{text.error()};
  return ReadCameraFromString(*text, path);
}

StatusOr<Camera> ReadCameraFromString(const std::string& yaml, const std::string& source_name) {
  return ParseYamlText(yaml, source_name,
                       [&](const cv::FileStorage& fs) { return ParseCamera(fs, source_name); });
}

std::string CameraToYamlString(const Camera& cam) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "image_width" << cam.image_width;
  fs << "image_height" << cam.image_height;
  const Eigen::Matrix3d k = cam.intrinsics.K();
  cv::Mat km(3, 3, CV_64F), rm(3, 3, CV_64F), tm(3, 1, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      km.at<double>(r, c) = k(r, c);
      rm.at<double>(r, c) = cam.rotation_cam_from_world(r, c);
    }
    tm.at<double>(r) = cam.translation_cam_from_world[r];
  }
  const Distortion& d = cam.distortion;
  cv::Mat dm = (cv::Mat_<double>(5, 1) << d.k1, d.k2, d.p1, d.p2, d.k3);
  fs << "camera_matrix" << km;
  fs << "distortion_coefficients" << dm;
  fs << "rotation" << rm;
  fs << "translation" << tm;
  fs << "units" << LengthUnitName(cam.units);
  if (cam.rms_px) fs << "rms" << *cam.rms_px;
  return fs.releaseAndGetString();
}

Status WriteCameraFile(const std::string& path, const Camera& camera) {
  return WriteFileAtomically(path, CameraToYamlString(camera));
}

std::string CameraNameFromPath(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

StatusOr<std::vector<NamedCamera>> ReadRig(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return Error{dir + ": not a folder"};
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".yaml" || ext == ".yml"))
      paths.push_back(entry.path().string());
  }
  if (paths.empty()) return Error{dir + ": no camera files (*.yaml)"};
  std::sort(paths.begin(), paths.end());
  std::vector<NamedCamera> rig;
  for (const std::string& p : paths) {
    auto cam = ReadCameraFile(p);
    if (!cam) return Error{cam.error()};
    rig.push_back({CameraNameFromPath(p), *cam});
  }
  return rig;
}

}  // namespace mocap
