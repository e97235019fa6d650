#include "server/reconstruction/merged_blobs.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "server/reconstruction/centroid_noise.h"

namespace mocap {
namespace {

struct CleanView {
  const Camera* camera;
  int slot;
  Eigen::Vector2d pixel;
};

// Markers linked by blobs they share, and those blobs.
struct Cluster {
  std::vector<int> markers;
  std::vector<const MergedBlob*> blobs;
};

int Find(std::vector<int>& parent, int m) {
  while (parent[m] != m) m = parent[m] = parent[parent[m]];
  return m;
}

std::vector<Cluster> FindClusters(const std::vector<MergedBlob>& blobs, int marker_count) {
  std::vector<int> parent(marker_count);
  std::iota(parent.begin(), parent.end(), 0);
  for (const MergedBlob& b : blobs) {
    for (size_t i = 1; i < b.markers.size(); ++i)
      parent[Find(parent, b.markers[i])] = Find(parent, b.markers[0]);
  }
  std::vector<int> cluster_of(marker_count, -1);
  std::vector<Cluster> clusters;
  for (const MergedBlob& b : blobs) {
    int& c = cluster_of[Find(parent, b.markers[0])];
    if (c < 0) c = static_cast<int>(clusters.size()), clusters.emplace_back();
    clusters[c].blobs.push_back(&b);
    for (int m : b.markers) {
      auto& ms = clusters[c].markers;
      if (std::find(ms.begin(), ms.end(), m) == ms.end()) ms.push_back(m);
    }
  }
  return clusters;
}

// The labelled points of `marker` that its triangulation used (all of them if it has none).
std::vector<CleanView> CleanViews(const Group& labelled, const std::vector<const Camera*>& cameras,
                                  const Marker3D& marker, int index) {
  std::vector<CleanView> out;
  for (const View& view : labelled.views) {
    const int slot = view.camera_slot;
    if (slot < 0 || slot >= static_cast<int>(cameras.size()) || cameras[slot] == nullptr) continue;
    const auto& used = marker.camera_slots;
    if (marker.position_m && std::find(used.begin(), used.end(), slot) == used.end()) continue;
    for (const protocol::Point2D& p : view.frame.points) {
      if (p.marker_index != index) continue;
      out.push_back({cameras[slot], slot, {p.x, p.y}});
      break;
    }
  }
  return out;
}

// The least-squares problem of one cluster: unknowns are the members' positions, stacked.
class ClusterProblem {
 public:
  // `noise_px`: a clean centroid's noise; `model_px`: how far a merged centroid is from the
  // model even without noise.
  ClusterProblem(std::vector<int> markers, std::vector<std::vector<CleanView>> clean,
                 std::vector<const MergedBlob*> blobs, const std::vector<const Camera*>& cameras,
                 double noise_px, double model_px)
      : markers_(std::move(markers)),
        clean_(std::move(clean)),
        blobs_(std::move(blobs)),
        cameras_(cameras),
        noise_px_(noise_px),
        model_px_(model_px) {}

  int Unknowns() const { return 3 * static_cast<int>(markers_.size()); }
  int Residuals() const {
    int n = 0;
    for (const auto& c : clean_) n += 2 * static_cast<int>(c.size());
    return n + 2 * static_cast<int>(blobs_.size());
  }
  // Pixel errors, merged ones scaled to a clean centroid's noise (so that `r` is the whitened
  // residual times noise_px); false: behind a camera.
  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, std::vector<double>* error_px) const {
    r->resize(Residuals());
    error_px->clear();
    int row = 0;
    for (size_t k = 0; k < markers_.size(); ++k) {
      for (const CleanView& v : clean_[k]) {
        const auto pixel = v.camera->ProjectToPixel(x.segment<3>(3 * k));
        if (!pixel) return false;
        r->segment<2>(row) = *pixel - v.pixel;
        error_px->push_back(r->segment<2>(row).norm());
        row += 2;
      }
    }
    for (const MergedBlob* b : blobs_) {
      const auto centroid = PredictedCentroid(*b, x);
      if (!centroid) return false;
      const Eigen::Vector2d e = centroid->first - b->pixel;
      error_px->push_back(e.norm());
      r->segment<2>(row) = centroid->second * e;
      row += 2;
    }
    return true;
  }
  size_t Local(int marker) const {
    return static_cast<size_t>(std::find(markers_.begin(), markers_.end(), marker) -
                               markers_.begin());
  }

 private:
  // The weighted mean of the members' projections, and the scale that gives its error the
  // noise of one clean centroid: the mean of the members' noisy centres has noise_px x
  // root(sum of squared weights) / sum of weights, plus the model's error.
  std::optional<std::pair<Eigen::Vector2d, double>> PredictedCentroid(
      const MergedBlob& b, const Eigen::VectorXd& x) const {
    const Camera& camera = *cameras_[b.camera_slot];
    const bool sized =
        std::all_of(b.size_m2.begin(), b.size_m2.end(), [](double s) { return s > 0; });
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double weights = 0, squares = 0;
    for (size_t i = 0; i < b.markers.size(); ++i) {
      const Eigen::Vector3d at = x.segment<3>(3 * Local(b.markers[i]));
      const auto pixel = camera.ProjectToPixel(at);
      const double depth = camera.PointInCam(at).z();
      if (!pixel || !(depth > 0)) return std::nullopt;
      const double w = sized ? b.size_m2[i] * std::pow(camera.intrinsics.fx / depth, 2) : 1.0;
      sum += w * *pixel;
      weights += w;
      squares += w * w;
    }
    const double mean_noise_px = noise_px_ * std::sqrt(squares) / weights;
    const double sigma_px = std::hypot(mean_noise_px, model_px_);
    return std::make_pair(Eigen::Vector2d(sum / weights), noise_px_ / sigma_px);
  }

  std::vector<int> markers_;
  std::vector<std::vector<CleanView>> clean_;
  std::vector<const MergedBlob*> blobs_;
  const std::vector<const Camera*>& cameras_;
  double noise_px_, model_px_;
};

// Gauss-Newton with a numeric Jacobian. Returns false when a step leaves the cameras' fronts.
bool Solve(const ClusterProblem& problem, Eigen::VectorXd* x, Eigen::MatrixXd* normal) {
  constexpr int kIterations = 8;
  constexpr double kStep_m = 1e-6;
  const int n = problem.Unknowns();
  Eigen::VectorXd r, r_plus, r_minus;
  std::vector<double> errors;
  Eigen::MatrixXd jacobian(problem.Residuals(), n);
  for (int iteration = 0; iteration < kIterations; ++iteration) {
    if (!problem.Evaluate(*x, &r, &errors)) return false;
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd plus = *x, minus = *x;
      plus[j] += kStep_m;
      minus[j] -= kStep_m;
      if (!problem.Evaluate(plus, &r_plus, &errors) || !problem.Evaluate(minus, &r_minus, &errors))
        return false;
      jacobian.col(j) = (r_plus - r_minus) / (2 * kStep_m);
    }
    *normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd step = normal->ldlt().solve(-jacobian.transpose() * r);
    if (!step.allFinite()) return false;
    *x += step;
    if (step.norm() < 1e-9) break;
  }
  return true;
}

// Whether blob `b` shows member m: no other member projects (from the starts) inside m's disc
// (its radius from its size at its depth) or within `hidden_px` of m. Closer, m's disc lies
// mostly inside the other's: neither the blob's centroid nor its area would change much were m
// not there (hidden in that camera, or dropped), so the blob says where m is only if m is known
// to be there.
bool Shows(const MergedBlob& b, int m, const std::vector<std::optional<Eigen::Vector3d>>& start,
           const std::vector<const Camera*>& cameras, double hidden_px) {
  const Camera& camera = *cameras[b.camera_slot];
  const auto at = camera.ProjectToPixel(*start[m]);
  const double depth_m = camera.PointInCam(*start[m]).z();
  if (!at || !(depth_m > 0)) return false;
  const size_t k = std::find(b.markers.begin(), b.markers.end(), m) - b.markers.begin();
  const double size_m2 = k < b.size_m2.size() ? b.size_m2[k] : 0;
  const double disc_px =
      size_m2 > 0 ? std::sqrt(size_m2 / M_PI) * camera.intrinsics.fx / depth_m : 0;
  const double radius_px = std::max(disc_px, hidden_px);
  for (int n : b.markers) {
    if (n == m || !start[n]) continue;
    const auto other = camera.ProjectToPixel(*start[n]);
    if (other && (*other - *at).norm() < radius_px) return false;
  }
  return true;
}

// Each member needs two measurements (clean views, or blobs that show it) and a start; members
// without go, with their blobs, until what is left is determined.
void Prune(Cluster* cluster, const std::vector<std::vector<CleanView>>& clean_by_marker,
           const std::vector<std::optional<Eigen::Vector3d>>& start,
           const std::vector<const Camera*>& cameras, double hidden_px) {
  const auto has = [](const MergedBlob* b, int m) {
    return std::find(b->markers.begin(), b->markers.end(), m) != b->markers.end();
  };
  auto& blobs = cluster->blobs;
  bool removed = true;
  while (removed) {
    removed = false;
    for (int m : cluster->markers) {
      int measurements = static_cast<int>(clean_by_marker[m].size());
      if (start[m])
        for (const MergedBlob* b : blobs)
          measurements += has(b, m) && Shows(*b, m, start, cameras, hidden_px);
      if (measurements >= 2 && start[m]) continue;
      const size_t before = blobs.size();
      blobs.erase(std::remove_if(blobs.begin(), blobs.end(),
                                 [&](const MergedBlob* b) { return has(b, m); }),
                  blobs.end());
      removed = removed || blobs.size() != before;
    }
    // Members left without a blob are plain triangulations, not part of the problem.
    auto& ms = cluster->markers;
    ms.erase(std::remove_if(ms.begin(), ms.end(),
                            [&](int m) {
                              return std::none_of(blobs.begin(), blobs.end(),
                                                  [&](const MergedBlob* b) { return has(b, m); });
                            }),
             ms.end());
  }
}

bool Determined(const Eigen::MatrixXd& normal, size_t members, double max_std_m_per_px) {
  const Eigen::MatrixXd covariance = normal.inverse();
  if (!covariance.allFinite()) return false;
  for (size_t k = 0; k < members; ++k) {
    const Eigen::Matrix3d block = covariance.block<3, 3>(3 * k, 3 * k);
    const double largest =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(block).eigenvalues().maxCoeff();
    if (!(largest >= 0) || std::sqrt(largest) > max_std_m_per_px) return false;
  }
  return true;
}

// The cluster's members' positions (stacked), or nullopt. A blob farther from the solution than
// 3 sigma (its noise and the model's) does not hold what it was thought to (a member hidden in
// that camera, a third marker in it): the worst goes first, and the rest is solved again.
// `cluster` keeps the markers and blobs used.
std::optional<Eigen::VectorXd> SolveCluster(
    Cluster* cluster, const std::vector<std::vector<CleanView>>& clean,
    const std::vector<std::optional<Eigen::Vector3d>>& start,
    const std::vector<const Camera*>& cameras, const MergedBlobOptions& options, double noise_px) {
  while (true) {
    Prune(cluster, clean, start, cameras, options.hidden_px);
    if (cluster->blobs.empty() || cluster->markers.size() > options.max_cluster_markers)
      return std::nullopt;
    std::vector<std::vector<CleanView>> members_clean;
    Eigen::VectorXd x(3 * cluster->markers.size());
    size_t clean_count = 0;
    for (size_t k = 0; k < cluster->markers.size(); ++k) {
      members_clean.push_back(clean[cluster->markers[k]]);
      clean_count += members_clean.back().size();
      x.segment<3>(3 * k) = *start[cluster->markers[k]];
    }
    const ClusterProblem problem(cluster->markers, members_clean, cluster->blobs, cameras, noise_px,
                                 options.model_px);
    if (problem.Residuals() <= problem.Unknowns()) return std::nullopt;
    Eigen::MatrixXd normal;
    Eigen::VectorXd r;
    std::vector<double> errors;
    if (!Solve(problem, &x, &normal) || !problem.Evaluate(x, &r, &errors)) return std::nullopt;
    size_t worst = 0;
    double worst_norm = 0;
    for (size_t b = 0; b < cluster->blobs.size(); ++b) {
      const double norm = r.segment<2>(2 * (clean_count + b)).norm();
      if (norm > worst_norm) worst_norm = norm, worst = b;
    }
    if (worst_norm > 3 * noise_px) {
      cluster->blobs.erase(cluster->blobs.begin() + worst);
      continue;
    }
    if (*std::max_element(errors.begin(), errors.end()) > options.max_residual_px)
      return std::nullopt;
    if (!Determined(normal, cluster->markers.size(), options.max_position_std_m_per_px))
      return std::nullopt;
    for (size_t k = 0; k < cluster->markers.size(); ++k) {
      const Eigen::Vector3d moved = x.segment<3>(3 * k) - *start[cluster->markers[k]];
      if (moved.norm() > options.max_shift_m) return std::nullopt;
    }
    return x;
  }
}

}  // namespace

int RefineWithMergedBlobs(const Group& labelled, const std::vector<const Camera*>& cameras_by_slot,
                          const std::vector<MergedBlob>& blobs,
                          const std::vector<std::optional<Eigen::Vector3d>>& prediction,
                          Frame3D* frame, const MergedBlobOptions& options) {
  const int marker_count = static_cast<int>(frame->markers.size());
  std::vector<MergedBlob> usable;
  for (const MergedBlob& b : blobs) {
    const bool known_camera = b.camera_slot >= 0 &&
                              b.camera_slot < static_cast<int>(cameras_by_slot.size()) &&
                              cameras_by_slot[b.camera_slot] != nullptr;
    const bool known_markers = b.markers.size() >= 2 && b.size_m2.size() == b.markers.size() &&
                               std::all_of(b.markers.begin(), b.markers.end(),
                                           [&](int m) { return m >= 0 && m < marker_count; });
    if (known_camera && known_markers) usable.push_back(b);
  }
  std::vector<std::vector<CleanView>> clean(marker_count);
  std::vector<std::optional<Eigen::Vector3d>> start(marker_count);
  for (int m = 0; m < marker_count; ++m) {
    start[m] = frame->markers[m].position_m;
    if (!start[m] && m < static_cast<int>(prediction.size())) start[m] = prediction[m];
  }
  std::vector<bool> needed(marker_count, false);
  for (const MergedBlob& b : usable)
    for (int m : b.markers) needed[m] = true;
  for (int m = 0; m < marker_count; ++m)
    if (needed[m]) clean[m] = CleanViews(labelled, cameras_by_slot, frame->markers[m], m);

  int gained = 0;
  const double noise_px = TypicalCentroidNoisePx(*frame, options.min_noise_px);
  for (Cluster& cluster : FindClusters(usable, marker_count)) {
    const auto x = SolveCluster(&cluster, clean, start, cameras_by_slot, options, noise_px);
    if (!x) continue;
    for (size_t k = 0; k < cluster.markers.size(); ++k) {
      const int m = cluster.markers[k];
      Marker3D& marker = frame->markers[m];
      gained += !marker.position_m.has_value();
      marker.position_m = x->segment<3>(3 * k);
      marker.camera_slots.clear();
      double squares = 0;
      size_t used = 0;
      for (const CleanView& v : clean[m]) {
        marker.camera_slots.push_back(v.slot);
        squares += std::pow((*v.camera->ProjectToPixel(*marker.position_m) - v.pixel).norm(), 2);
        ++used;
      }
      for (const MergedBlob* b : cluster.blobs) {
        if (std::count(b->markers.begin(), b->markers.end(), m) == 0) continue;
        marker.camera_slots.push_back(b->camera_slot);
      }
      marker.rms_reprojection_px = used > 0 ? std::sqrt(squares / static_cast<double>(used)) : 0;
    }
  }
  return gained;
}

}  // namespace mocap
