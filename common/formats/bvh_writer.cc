#include "common/formats/bvh_writer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <deque>
#include <functional>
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

std::string Xyz(const Eigen::Vector3d& b) {
  return FormatCoordinate(b.x()) + " " + FormatCoordinate(b.y()) + " " + FormatCoordinate(b.z());
}

std::string FrameTimeText(const MarkerTake& take) {
  const double period = take.frame_rate_hz > 0 ? 1.0 / take.frame_rate_hz : 0;
  char frame_time[48];
  std::snprintf(frame_time, sizeof frame_time, "%.9f", period);
  return frame_time;
}

bool RootIsMarker(const BvhRoot& root, const BvhOptions& options) {
  return options.reference_marker && root.markers.size() == 1 &&
         root.markers[0] == *options.reference_marker;
}

// ---- kRotational ----

// Euler angles (radians) of R = Rz(z) * Rx(x) * Ry(y), the one of the two equivalent solutions
// (each angle up to whole turns) nearest to `previous`.
Eigen::Vector3d EulerZxyNear(const Eigen::Matrix3d& r, const Eigen::Vector3d& previous) {
  const double x = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  double z, y;
  if (std::abs(r(2, 1)) < 1 - 1e-12) {
    z = std::atan2(-r(0, 1), r(1, 1));
    y = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: only z + y (or z - y) is defined; keep y
    y = previous.z();
    const Eigen::Matrix3d ry_inv =
        Eigen::AngleAxisd(-y, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Matrix3d rz_rx = r * ry_inv;
    z = std::atan2(rz_rx(1, 0), rz_rx(0, 0));
  }
  auto near = [](double angle, double target) {
    return angle + 2 * M_PI * std::round((target - angle) / (2 * M_PI));
  };
  // (z, x, y) and (z + pi, pi - x, y + pi) are the same rotation.
  const Eigen::Vector3d a(near(z, previous.x()), near(x, previous.y()), near(y, previous.z()));
  const Eigen::Vector3d b(near(z + M_PI, previous.x()), near(M_PI - x, previous.y()),
                          near(y + M_PI, previous.z()));
  return (a - previous).squaredNorm() <= (b - previous).squaredNorm() ? a : b;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}

// Per-frame geometry of the tree in BVH coordinates.
class RotationalSkeleton {
 public:
  RotationalSkeleton(const MarkerTake& take, const BvhOptions& options)
      : take_(take), root_(ChooseBvhRoot(take, options)), tree_(BuildBvhTree(take, options)) {
    root_track_ = RootTrack(take, root_);
    ComputeRest();
    ComputeGlobalRotations();
  }

  void Write(std::ostream& out) const {
    out << "HIERARCHY\nROOT " << root_.name << "\n{\n\tOFFSET 0.000000 0.000000 0.000000\n"
        << "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
    bool any_child = false;
    for (size_t j = 0; j < tree_.size(); ++j) {
      if (tree_[j].parent == -1) WriteJoint(out, static_cast<int>(j), 1), any_child = true;
    }
    if (!any_child) out << "\tEnd Site\n\t{\n\t\tOFFSET 0.000000 0.000000 0.000000\n\t}\n";
    out << "}\nMOTION\nFrames: " << take_.frame_count() << "\nFrame Time: " << FrameTimeText(take_)
        << "\n";
    std::vector<Eigen::Vector3d> previous(tree_.size(), Eigen::Vector3d::Zero());
    for (int f = 0; f < take_.frame_count(); ++f) {
      out << Xyz(ToBvh(root_track_[f], take_.up_axis)) << " 0.000000 0.000000 0.000000";
      for (size_t j = 0; j < tree_.size(); ++j) {
        const int parent = tree_[j].parent;
        const Eigen::Quaterniond parent_rotation =
            parent < 0 ? Eigen::Quaterniond::Identity() : global_[f][parent];
        const Eigen::Matrix3d local =
            (parent_rotation.inverse() * global_[f][j]).toRotationMatrix();
        previous[j] = EulerZxyNear(local, previous[j]);
        const Eigen::Vector3d deg = previous[j] * (180.0 / M_PI);
        out << " " << FormatCoordinate(deg.x()) << " " << FormatCoordinate(deg.y()) << " "
            << FormatCoordinate(deg.z());
      }
      out << "\n";
    }
  }

 private:
  bool RootSeen(int f) const {
    for (int m : root_.markers) {
      if (!take_.IsVisible(f, m)) return false;
    }
    return true;
  }
  // The bone of joint j in frame f (BVH coordinates), if both ends are seen.
  std::optional<Eigen::Vector3d> BoneVector(int f, int j) const {
    const BvhTreeJoint& joint = tree_[j];
    if (!take_.IsVisible(f, joint.marker)) return std::nullopt;
    Eigen::Vector3d head;
    if (joint.from_marker >= 0) {
      if (!take_.IsVisible(f, joint.from_marker)) return std::nullopt;
      head = take_.positions[f][joint.from_marker];
    } else {
      if (!RootSeen(f)) return std::nullopt;
      head = root_track_[f];
    }
    const Eigen::Vector3d bone = ToBvh(take_.positions[f][joint.marker] - head, take_.up_axis);
    if (!(bone.norm() > 0)) return std::nullopt;
    return bone;
  }

  void ComputeRest() {
    rest_.assign(tree_.size(), Eigen::Vector3d::Zero());
    for (size_t j = 0; j < tree_.size(); ++j) {
      Eigen::Vector3d direction_sum = Eigen::Vector3d::Zero();
      std::vector<double> lengths;
      for (int f = 0; f < take_.frame_count(); ++f) {
        if (auto bone = BoneVector(f, static_cast<int>(j))) {
          direction_sum += bone->normalized();
          lengths.push_back(bone->norm());
        }
      }
      const Eigen::Vector3d direction =
          direction_sum.norm() > 0 ? direction_sum.normalized() : Eigen::Vector3d::UnitY();
      rest_[j] = direction * Median(lengths);
    }
  }

  void ComputeGlobalRotations() {
    const int frames = take_.frame_count();
    global_.assign(frames,
                   std::vector<Eigen::Quaterniond>(tree_.size(), Eigen::Quaterniond::Identity()));
    for (size_t j = 0; j < tree_.size(); ++j) {
      const Eigen::Vector3d rest = rest_[j].norm() > 0 ? rest_[j] : Eigen::Vector3d::UnitY();
      std::optional<Eigen::Quaterniond> held;
      int first_seen = -1;
      for (int f = 0; f < frames; ++f) {
        if (auto bone = BoneVector(f, static_cast<int>(j))) {
          held = Eigen::Quaterniond::FromTwoVectors(rest, *bone);
          if (first_seen < 0) first_seen = f;
        }
        if (held) global_[f][j] = *held;
      }
      for (int f = 0; f < first_seen; ++f) global_[f][j] = global_[first_seen][j];
    }
  }

  void WriteJoint(std::ostream& out, int j, int depth) const {
    const std::string tabs(static_cast<size_t>(depth), '\t');
    const BvhTreeJoint& joint = tree_[j];
    const Eigen::Vector3d offset =
        joint.parent < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(rest_[joint.parent]);
    out << tabs << "JOINT " << take_.marker_names[joint.marker] << "\n"
        << tabs << "{\n"
        << tabs << "\tOFFSET " << Xyz(offset) << "\n"
        << tabs << "\tCHANNELS 3 Zrotation Xrotation Yrotation\n";
    bool any_child = false;
    for (size_t c = 0; c < tree_.size(); ++c) {
      if (tree_[c].parent == j) WriteJoint(out, static_cast<int>(c), depth + 1), any_child = true;
    }
    if (!any_child) {
      out << tabs << "\tEnd Site\n"
          << tabs << "\t{\n"
          << tabs << "\t\tOFFSET " << Xyz(rest_[j]) << "\n"
          << tabs << "\t}\n";
    }
    out << tabs << "}\n";
  }

  const MarkerTake& take_;
  const BvhRoot root_;
  const std::vector<BvhTreeJoint> tree_;
  std::vector<Eigen::Vector3d> root_track_;              // take coordinates
  std::vector<Eigen::Vector3d> rest_;                    // [joint], BVH coordinates
  std::vector<std::vector<Eigen::Quaterniond>> global_;  // [frame][joint], BVH coordinates
};

void WriteMarkerBvh(std::ostream& out, const MarkerTake& take, const BvhOptions& options) {
  const BvhRoot root = ChooseBvhRoot(take, options);
  const std::vector<Eigen::Vector3d> root_track = RootTrack(take, root);
  const bool root_is_marker = RootIsMarker(root, options);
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
  auto xyz = [&](const Eigen::Vector3d& p) { return Xyz(ToBvh(p, take.up_axis)); };
  out << "HIERARCHY\nROOT " << root.name << "\n{\n\tOFFSET 0.000000 0.000000 0.000000\n"
      << "\tCHANNELS 3 Xposition Yposition Zposition\n";
  for (int m : joints) {
    out << "\tJOINT " << take.marker_names[m] << "\n\t{\n\t\tOFFSET " << xyz(rest[m])
        << "\n\t\tCHANNELS 3 Xposition Yposition Zposition\n"
        << "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0.000000 0.000000 0.000000\n\t\t}\n\t}\n";
  }
  out << "}\nMOTION\nFrames: " << take.frame_count() << "\nFrame Time: " << FrameTimeText(take)
      << "\n";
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

std::optional<BvhSkeleton> ParseBvhSkeleton(const std::string& name) {
  if (name == "markers") return BvhSkeleton::kMarkers;
  if (name == "rotational") return BvhSkeleton::kRotational;
  return std::nullopt;
}

std::vector<BvhTreeJoint> BuildBvhTree(const MarkerTake& take, const BvhOptions& options) {
  const int markers = take.marker_count();
  const BvhRoot root = ChooseBvhRoot(take, options);
  std::vector<std::vector<int>> neighbours(static_cast<size_t>(markers));
  for (const Bone& bone : options.bones) {
    if (bone.from < 0 || bone.from >= markers || bone.to < 0 || bone.to >= markers) continue;
    neighbours[bone.from].push_back(bone.to);
    neighbours[bone.to].push_back(bone.from);
  }
  // Breadth first: edges (from, to) in discovery order; from = -1 is the root point.
  std::vector<std::pair<int, int>> edges;
  std::vector<bool> reached(static_cast<size_t>(markers), false);
  std::deque<int> queue;
  auto grow = [&] {
    while (!queue.empty()) {
      const int m = queue.front();
      queue.pop_front();
      for (int n : neighbours[m]) {
        if (reached[n]) continue;
        reached[n] = true;
        edges.emplace_back(RootIsMarker(root, options) && m == root.markers[0] ? -1 : m, n);
        queue.push_back(n);
      }
    }
  };
  if (RootIsMarker(root, options)) {
    reached[root.markers[0]] = true;
    queue.push_back(root.markers[0]);
  } else {
    for (int m : root.markers) {
      reached[m] = true;
      edges.emplace_back(-1, m);
      queue.push_back(m);
    }
  }
  grow();
  for (int m = 0; m < markers; ++m) {
    if (reached[m]) continue;
    reached[m] = true;
    edges.emplace_back(-1, m);
    queue.push_back(m);
    grow();
  }
  // Depth-first order, as BVH nests the joints.
  std::vector<BvhTreeJoint> tree;
  std::function<void(int, int)> visit = [&](int from, int parent) {
    for (const auto& [edge_from, edge_to] : edges) {
      if (edge_from != from) continue;
      tree.push_back({edge_to, from, parent});
      visit(edge_to, static_cast<int>(tree.size()) - 1);
    }
  };
  visit(-1, -1);
  return tree;
}

void WriteBvh(std::ostream& out, const MarkerTake& take, const BvhOptions& options) {
  if (options.skeleton == BvhSkeleton::kRotational) {
    RotationalSkeleton(take, options).Write(out);
  } else {
    WriteMarkerBvh(out, take, options);
  }
}

Status WriteBvhFile(const std::string& path, const MarkerTake& take, const BvhOptions& options) {
  std::ostringstream out;
  WriteBvh(out, take, options);
  return WriteFileAtomically(path, out.str());
}

}  // namespace mocap
