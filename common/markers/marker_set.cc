#include "common/markers/marker_set.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <set>
#include <utility>

#include "common/util/atomic_file.h"
#include "common/util/yaml_guard.h"

namespace mocap {

int MarkerSet::IndexOf(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

std::optional<double> PoseDistanceM(const std::vector<std::optional<Eigen::Vector3d>>& pose_m,
                                    int a, int b) {
  const auto in_pose = [&](int m) {
    return m >= 0 && static_cast<size_t>(m) < pose_m.size() && pose_m[m].has_value();
  };
  if (!in_pose(a) || !in_pose(b)) return std::nullopt;
  return (*pose_m[a] - *pose_m[b]).norm();
}

std::optional<double> MarkerSet::PoseDistanceM(int a, int b) const {
  return mocap::PoseDistanceM(pose_m, a, b);
}

int MarkerSet::PosedCount() const {
  return static_cast<int>(std::count_if(pose_m.begin(), pose_m.end(),
                                        [](const auto& at) { return at.has_value(); }));
}

std::string StripSubjectPrefix(const std::string& label) {
  const auto colon = label.rfind(':');
  std::string name = colon == std::string::npos ? label : label.substr(colon + 1);
  const auto end = name.find_last_not_of(' ');
  return end == std::string::npos ? "" : name.substr(0, end + 1);
}

namespace {

// `name` with its left/right mark swapped ("LANK" -> "RANK"), or "" when it has none.
std::string OtherSideName(const std::string& name) {
  struct Affix {
    const char* left;
    const char* right;
    bool prefix;
  };
  static constexpr Affix kAffixes[] = {
      {"Left", "Right", true}, {"left", "right", true}, {"L_", "R_", true}, {"l_", "r_", true},
      {"L", "R", true},        {"_L", "_R", false},     {"_l", "_r", false}};
  for (const Affix& affix : kAffixes) {
    for (const auto& [from, to] :
         {std::pair{affix.left, affix.right}, std::pair{affix.right, affix.left}}) {
      const std::string mark = from;
      if (name.size() <= mark.size() + 1) continue;  // the mark and at least two more characters
      const size_t at = affix.prefix ? 0 : name.size() - mark.size();
      if (name.compare(at, mark.size(), mark) != 0) continue;
      std::string other = name;
      other.replace(at, mark.size(), to);
      return other;
    }
  }
  return "";
}

}  // namespace

std::vector<int> MirrorMarkers(const MarkerSet& set) {
  std::vector<int> mirror(set.names.size(), -1);
  for (size_t m = 0; m < set.names.size(); ++m) {
    const std::string other = OtherSideName(set.names[m]);
    if (other.empty()) continue;
    const int n = set.IndexOf(other);
    if (n >= 0 && OtherSideName(other) == set.names[m]) mirror[m] = n;
  }
  return mirror;
}

Status ValidateMarkerSet(const MarkerSet& set, const std::string& source) {
  if (set.names.empty()) return Error{source + ": marker set has no markers"};
  if (set.size() > kMaxMarkers)
    return Error{source + ": " + std::to_string(set.size()) + " markers, more than the limit of " +
                 std::to_string(kMaxMarkers)};
  std::set<std::string> seen;
  for (const std::string& name : set.names) {
    if (name.empty() || static_cast<int>(name.size()) > kMaxMarkerNameLength)
      return Error{source + ": marker name '" + name + "' is empty or longer than " +
                   std::to_string(kMaxMarkerNameLength)};
    if (!seen.insert(name).second) return Error{source + ": duplicate marker name '" + name + "'"};
  }
  for (const Bone& b : set.bones) {
    if (b.from < 0 || b.to < 0 || b.from >= set.size() || b.to >= set.size() || b.from == b.to)
      return Error{source + ": bone (" + std::to_string(b.from) + ", " + std::to_string(b.to) +
                   ") does not join two different markers"};
  }
  if (set.reference && (*set.reference < 0 || *set.reference >= set.size()))
    return Error{source + ": reference marker index out of range"};
  if (!set.pose_m.empty() && set.pose_m.size() != set.names.size())
    return Error{source + ": the pose has " + std::to_string(set.pose_m.size()) + " entries for " +
                 std::to_string(set.size()) + " markers"};
  for (size_t m = 0; m < set.pose_m.size(); ++m)
    if (set.pose_m[m] && !set.pose_m[m]->allFinite())
      return Error{source + ": pose of marker '" + set.names[m] + "' is not finite"};
  return OkStatus();
}

namespace {

// `pose_m: [[NAME, x, y, z], ...]` (metres) into set->pose_m; an absent key is no pose.
Status ParsePose(const cv::FileNode& pose, const std::string& source, MarkerSet* set) {
  if (pose.empty()) return OkStatus();
  const std::string key = source + ": key 'pose_m': ";
  if (!pose.isSeq()) return Error{key + "expected a list of [name, x, y, z]"};
  if (pose.size() > set->names.size())
    return Error{key + std::to_string(pose.size()) + " entries for " + std::to_string(set->size()) +
                 " markers"};
  set->pose_m.assign(set->names.size(), std::nullopt);
  for (const cv::FileNode& entry : pose) {
    if (!entry.isSeq() || entry.size() != 4 || !entry[0].isString())
      return Error{key + "expected entries [name, x, y, z]"};
    const std::string name = static_cast<std::string>(entry[0]);
    const int m = set->IndexOf(name);
    if (m < 0) return Error{key + "'" + name + "' is not one of the markers"};
    if (set->pose_m[m]) return Error{key + "'" + name + "' is given twice"};
    Eigen::Vector3d at;
    for (int i = 0; i < 3; ++i) {
      if (!entry[i + 1].isReal() && !entry[i + 1].isInt())
        return Error{key + "'" + name + "': x, y, z must be numbers"};
      at[i] = static_cast<double>(entry[i + 1]);
    }
    if (!at.allFinite()) return Error{key + "'" + name + "': x, y, z must be finite"};
    set->pose_m[m] = at;
  }
  return OkStatus();
}

StatusOr<MarkerSet> ParseMarkerSet(const cv::FileStorage& fs, const std::string& source) {
  MarkerSet set;
  const cv::FileNode markers = fs["markers"];
  if (markers.empty() || !markers.isSeq())
    return Error{source + ": key 'markers': missing or not a list"};
  if (markers.size() > static_cast<size_t>(kMaxMarkers))
    return Error{source + ": key 'markers': more than " + std::to_string(kMaxMarkers) + " markers"};
  for (const cv::FileNode& m : markers) {
    // Either a plain name or a map with a `name` key (the face/init files use maps).
    const cv::FileNode name_node = m.isMap() ? m["name"] : m;
    if (!name_node.isString()) return Error{source + ": key 'markers': every entry needs a name"};
    set.names.push_back(static_cast<std::string>(name_node));
  }
  const cv::FileNode bones = fs["bones"];
  if (!bones.empty()) {
    if (!bones.isSeq()) return Error{source + ": key 'bones': expected a list of name pairs"};
    for (const cv::FileNode& b : bones) {
      if (!b.isSeq() || b.size() != 2 || !b[0].isString() || !b[1].isString())
        return Error{source + ": key 'bones': expected pairs of marker names"};
      const int from = set.IndexOf(static_cast<std::string>(b[0]));
      const int to = set.IndexOf(static_cast<std::string>(b[1]));
      if (from < 0 || to < 0)
        return Error{source + ": key 'bones': unknown marker in [" +
                     static_cast<std::string>(b[0]) + ", " + static_cast<std::string>(b[1]) + "]"};
      set.bones.push_back({from, to});
    }
  }
  const cv::FileNode reference = fs["reference"];
  if (!reference.empty()) {
    const int index = reference.isString() ? set.IndexOf(static_cast<std::string>(reference)) : -1;
    if (index < 0) return Error{source + ": key 'reference': not one of the markers"};
    set.reference = index;
  }
  if (Status pose = ParsePose(fs["pose_m"], source, &set); !pose) return Error{pose.error()};
  Status valid = ValidateMarkerSet(set, source);
  if (!valid) return Error{valid.error()};
  return set;
}

}  // namespace

StatusOr<MarkerSet> ReadMarkerSetFile(const std::string& path) {
  auto text = ReadYamlFile(path, "a marker set file");
  if (!text) return Error{text.error()};
  return ReadMarkerSetFromString(*text, path);
}

StatusOr<MarkerSet> ReadMarkerSetFromString(const std::string& yaml, const std::string& source) {
  return ParseYamlText(yaml, source,
                       [&](const cv::FileStorage& fs) { return ParseMarkerSet(fs, source); });
}

Status WriteMarkerSetFile(const std::string& path, const MarkerSet& set) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "markers"
     << "[";
  for (const std::string& n : set.names) fs << n;
  fs << "]";
  fs << "bones"
     << "[";
  for (const Bone& b : set.bones) fs << "[" << set.names[b.from] << set.names[b.to] << "]";
  fs << "]";
  if (set.reference) fs << "reference" << set.names[*set.reference];
  if (!set.pose_m.empty()) {
    fs << "pose_m"
       << "[";
    for (size_t m = 0; m < set.pose_m.size(); ++m) {
      if (!set.pose_m[m]) continue;
      fs << "[:" << set.names[m] << set.pose_m[m]->x() << set.pose_m[m]->y() << set.pose_m[m]->z()
         << "]";
    }
    fs << "]";
  }
  return WriteFileAtomically(path, fs.releaseAndGetString());
}

}  // namespace mocap
