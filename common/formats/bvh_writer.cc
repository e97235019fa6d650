#include "common/formats/bvh_writer.h"

#include <algorithm>
#include <sstream>

#include "common/formats/number_format.h"
#include "common/util/atomic_file.h"

namespace mocap {
namespace {

// Z-up take coordinates to BVH's Y up.
Eigen::Vector3d ToBvh(const Eigen::Vector3d& p, UpAxis up) {
  return up == UpAxis::kZ ? Eigen::Vector3d(p.x(), p.z(), -p.y()) : p;
}

// Root positions per frame (take coordinates), following the fallbacks in the header.
std::vector<Eigen::Vector3d> RootTrack(const MarkerTake& take, const BvhRoot& root) {
  std::vector<Eigen::Vector3d> track(take.frame_count(), Eigen::Vector3d::Zero());
  Eigen::Vector3d last = Eigen::Vector3d::Zero();
  for (int f = 0; f < take.frame_count(); ++f) {
    auto centroid = [&](auto&& markers) -> std::optional<Eigen::Vector3d> {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (int m : markers) {
        if (take.IsVisible(f, m)) sum += take.positions[f][m], ++n;
      }
      if (n == 0) return std::nullopt;
      return sum / n;
    };
    std::vector<int> all(take.marker_count());
    for (int m = 0; m < take.marker_count(); ++m) all[m] = m;
    std::optional<Eigen::Vector3d> p = centroid(root.markers);
    if (!p) p = centroid(all);
    if (p) last = *p;
    track[f] = last;
  }
  return track;
}

}  // namespace

BvhRoot ChooseBvhRoot(const MarkerTake& take, const BvhOptions& options) {
  if (options.reference_marker && *options.reference_marker >= 0 &&
      *options.reference_marker < take.marker_count()) {
    return {take.marker_names[*options.reference_marker], {*options.reference_marker}};
  }
  BvhRoot pelvis{"pelvis", {}};
  for (const char* name : {"LFWT", "RFWT", "LBWT", "RBWT"}) {
    const auto it = std::find(take.marker_names.begin(), take.marker_names.end(), name);
    if (it != take.marker_names.end()) {
      pelvis.markers.push_back(static_cast<int>(it - take.marker_names.begin()));
    }
  }
  if (pelvis.markers.size() == 4) return pelvis;
  BvhRoot all{"centroid", {}};
  for (int m = 0; m < take.marker_count(); ++m) all.markers.push_back(m);
  return all;
}

void WriteBvh(std::ostream& out, const MarkerTake& take, const BvhOptions& options) {
  const BvhRoot root = ChooseBvhRoot(take, options);
  const std::vector<Eigen::Vector3d> root_track = RootTrack(take, root);
  const bool root_is_marker = options.reference_marker && root.markers.size() == 1 &&
                              root.markers[0] == *options.reference_marker;
  std::vector<int> joints;
  for (int m = 0; m < take.marker_count(); ++m) {
    if (!(root_is_marker && m == root.markers[0])) joints.push_back(m);
  }
  // Rest offsets: mean position relative to the root where the marker is seen.
  std::vector<Eigen::Vector3d> rest(take.marker_count(), Eigen::Vector3d::Zero());
  for (int m : joints) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int f = 0; f < take.frame_count(); ++f) {
      if (take.IsVisible(f, m)) sum += take.positions[f][m] - root_track[f], ++n;
    }
    if (n > 0) rest[m] = sum / n;
  }
  auto xyz = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d b = ToBvh(p, take.up_axis);
    return FormatCoordinate(b.x()) + " " + FormatCoordinate(b.y()) + " " +
           FormatCoordinate(b.z());
  };
  out << "HIERARCHY\nROOT " << root.name << "\n{\n\tOFFSET 0.000000 0.000000 0.000000\n"
      << "\tCHANNELS 3 Xposition Yposition Zposition\n";
  for (int m : joints) {
    out << "\tJOINT " << take.marker_names[m] << "\n\t{\n\t\tOFFSET " << xyz(rest[m])
        << "\n\t\tCHANNELS 3 Xposition Yposition Zposition\n"
        << "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0.000000 0.000000 0.000000\n\t\t}\n\t}\n";
  }
  const double period = take.frame_rate_hz > 0 ? 1.0 / take.frame_rate_hz : 0;
  char frame_time[48];
  std::snprintf(frame_time, sizeof frame_time, "%.9f", period);
  out << "}\nMOTION\nFrames: " << take.frame_count() << "\nFrame Time: " << frame_time << "\n";
  for (int f = 0; f < take.frame_count(); ++f) {
    out << xyz(root_track[f]);
    for (int m : joints) {
      const Eigen::Vector3d local =
          take.IsVisible(f, m) ? Eigen::Vector3d(take.positions[f][m] - root_track[f]) : rest[m];
      out << " " << xyz(local);
    }
    out << "\n";
  }
}

Status WriteBvhFile(const std::string& path, const MarkerTake& take, const BvhOptions& options) {
  std::ostringstream out;
  WriteBvh(out, take, options);
  return WriteFileAtomically(path, out.str());
}

}  // namespace mocap
