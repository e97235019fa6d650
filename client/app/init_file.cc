#include "client/app/init_file.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <set>
#include <sstream>

#include "common/markers/marker_set.h"
#include "common/util/atomic_file.h"
#include "common/util/yaml_guard.h"

namespace mocap {
namespace {

StatusOr<std::vector<MarkerTracker::NamedPosition>> ParseInit(const cv::FileStorage& fs,
                                                              const std::string& source) {
  const cv::FileNode list = fs["markers"];
  if (list.empty() || !list.isSeq()) return Error{source + ": key 'markers': expected a list"};
  if (static_cast<int>(list.size()) > kMaxMarkers) {
    return Error{source + ": more than " + std::to_string(kMaxMarkers) + " markers"};
  }
  std::vector<MarkerTracker::NamedPosition> markers;
  std::set<std::string> names;
  int index = 0;
  for (const cv::FileNode& node : list) {
    const std::string where = source + ": markers[" + std::to_string(index++) + "]";
    auto is_number = [](const cv::FileNode& n) { return n.isReal() || n.isInt(); };
    if (!node.isMap() || !node["name"].isString() || !is_number(node["x"]) ||
        !is_number(node["y"])) {
      return Error{where + ": expected {name: text, x: pixels, y: pixels}"};
    }
    MarkerTracker::NamedPosition m{
        static_cast<std::string>(node["name"]),
        {static_cast<double>(node["x"]), static_cast<double>(node["y"])}};
    if (m.name.empty() || static_cast<int>(m.name.size()) > kMaxMarkerNameLength) {
      return Error{where + ": name must have 1 to " + std::to_string(kMaxMarkerNameLength) +
                   " characters"};
    }
    if (!names.insert(m.name).second) return Error{where + ": duplicate name '" + m.name + "'"};
    if (!std::isfinite(m.pixel.x()) || !std::isfinite(m.pixel.y())) {
      return Error{where + ": position is not finite"};
    }
    markers.push_back(m);
  }
  return markers;
}

}  // namespace

StatusOr<std::vector<MarkerTracker::NamedPosition>> ReadInitFromString(const std::string& yaml,
                                                                       const std::string& source) {
  return ParseYamlText(yaml, source,
                       [&](const cv::FileStorage& fs) { return ParseInit(fs, source); });
}

StatusOr<std::vector<MarkerTracker::NamedPosition>> ReadInitFile(const std::string& path) {
  auto text = ReadYamlFile(path, "an init file");
  if (!text) return Error{text.error()};
  return ReadInitFromString(*text, path);
}

Status WriteInitFile(const std::string& path,
                     const std::vector<MarkerTracker::NamedPosition>& markers) {
  std::ostringstream out;
  out << "%YAML:1.0\nmarkers:\n";
  out.precision(10);
  for (const auto& m : markers) {
    out << "  - {name: \"" << m.name << "\", x: " << m.pixel.x() << ", y: " << m.pixel.y() << "}\n";
  }
  return WriteFileAtomically(path, out.str());
}

}  // namespace mocap
