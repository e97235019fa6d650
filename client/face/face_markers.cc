#include "client/face/face_markers.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <set>

#include "common/util/yaml_guard.h"

namespace mocap {
namespace {

constexpr size_t kMaxNameLength = 64;

bool IsNumber(const cv::FileNode& n) { return n.isReal() || n.isInt(); }

bool IsRigid(const cv::FileNode& node, const std::string& name) {
  if (name.rfind("rigid_", 0) == 0) return true;
  const cv::FileNode flag = node["rigid"];
  if (flag.isInt()) return static_cast<int>(flag) != 0;
  if (flag.isString()) {
    const std::string text = static_cast<std::string>(flag);
    return text == "true" || text == "yes" || text == "1";
  }
  return false;
}

StatusOr<std::vector<FaceMarker>> ParseList(const cv::FileStorage& fs, const std::string& source) {
  const cv::FileNode list = fs["markers"];
  if (list.empty() || !list.isSeq()) return Error{source + ": key 'markers': expected a list"};
  if (static_cast<int>(list.size()) > kMaxFaceMarkers) {
    return Error{source + ": more than " + std::to_string(kMaxFaceMarkers) + " markers"};
  }
  std::vector<FaceMarker> markers;
  std::set<std::string> names;
  int index = 0;
  for (const cv::FileNode& node : list) {
    const std::string where = source + ": markers[" + std::to_string(index++) + "]";
    if (!node.isMap() || !node["name"].isString() || !IsNumber(node["x"]) || !IsNumber(node["y"])) {
      return Error{where + ": expected {name: text, x: pixels, y: pixels}"};
    }
    FaceMarker m;
    m.name = static_cast<std::string>(node["name"]);
    m.first_px = {static_cast<float>(static_cast<double>(node["x"])),
                  static_cast<float>(static_cast<double>(node["y"]))};
    if (m.name.empty() || m.name.size() > kMaxNameLength ||
        m.name.find_first_of(" \t{}") != std::string::npos) {
      return Error{where + ": name must have 1 to " + std::to_string(kMaxNameLength) +
                   " characters, without spaces or braces"};
    }
    if (!names.insert(m.name).second) return Error{where + ": duplicate name '" + m.name + "'"};
    if (!std::isfinite(m.first_px.x) || !std::isfinite(m.first_px.y)) {
      return Error{where + ": position is not finite"};
    }
    m.rigid = IsRigid(node, m.name);
    markers.push_back(m);
  }
  return markers;
}

}  // namespace

StatusOr<std::vector<FaceMarker>> ParseFaceMarkers(const std::string& yaml,
                                                   const std::string& source) {
  return ParseYamlText(yaml, source,
                       [&](const cv::FileStorage& fs) { return ParseList(fs, source); });
}

StatusOr<std::vector<FaceMarker>> ReadFaceMarkersFile(const std::string& path) {
  auto text = ReadYamlFile(path, "a face marker file");
  if (!text) return Error{text.error()};
  return ParseFaceMarkers(*text, path);
}

}  // namespace mocap
