#include "common/geometry/robust_triangulation.h"

#include <Eigen/Dense>
#include <cmath>

namespace mocap {
namespace {

// Per-view reprojection errors of `p`; +inf where the point is behind the camera.
std::vector<double> Errors(const std::vector<Observation>& observations, const Eigen::Vector3d& p) {
  std::vector<double> errors;
  errors.reserve(observations.size());
  for (const Observation& obs : observations) {
    const auto pixel = obs.camera->ProjectToPixel(p);
    errors.push_back(pixel ? (*pixel - obs.pixel).norm() : INFINITY);
  }
  return errors;
}

std::vector<int> InliersOf(const std::vector<double>& errors, double threshold) {
  std::vector<int> inliers;
  for (size_t i = 0; i < errors.size(); ++i)
    if (errors[i] <= threshold) inliers.push_back(static_cast<int>(i));
  return inliers;
}

std::vector<Observation> Subset(const std::vector<Observation>& observations,
                                const std::vector<int>& indices) {
  std::vector<Observation> subset;
  subset.reserve(indices.size());
  for (int i : indices) subset.push_back(observations[i]);
  return subset;
}

// Stacked pixel residuals (projected - measured) of every observation; false if behind a camera.
bool Residuals(const std::vector<Observation>& observations, const Eigen::Vector3d& p,
               Eigen::VectorXd* residuals) {
  residuals->resize(2 * observations.size());
  for (size_t i = 0; i < observations.size(); ++i) {
    const auto pixel = observations[i].camera->ProjectToPixel(p);
    if (!pixel) return false;
    residuals->segment<2>(2 * i) = *pixel - observations[i].pixel;
  }
  return true;
}

// The point of `inliers` (refined), all within the threshold: where the fit leaves a view
// beyond it (the least-squares point spreads the error), that view goes and the rest is solved
// again, down to two views. `dlt_of_inliers`: the DLT of exactly these inliers when known.
std::optional<RobustTriangulatedPoint> Finish(
    const std::vector<Observation>& observations, std::vector<int> inliers,
    const RobustTriangulationOptions& options,
    std::optional<TriangulatedPoint> dlt_of_inliers = {}) {
  while (true) {
    const std::vector<Observation> subset = Subset(observations, inliers);
    auto point = dlt_of_inliers ? std::move(dlt_of_inliers) : TriangulateDlt(subset, options.dlt);
    dlt_of_inliers.reset();
    if (!point) return std::nullopt;
    if (options.refine) {
      point->point_in_world = RefineReprojection(subset, point->point_in_world);
      point->reprojection_error_px = Errors(subset, point->point_in_world);
      double sum_sq = 0;
      for (double e : point->reprojection_error_px) sum_sq += e * e;
      point->rms_reprojection_error_px = std::sqrt(sum_sq / subset.size());
    }
    const std::vector<double>& errors = point->reprojection_error_px;
    size_t worst = 0;
    for (size_t i = 0; i < errors.size(); ++i)
      if (!(errors[i] <= errors[worst])) worst = i;  // NaN counts as the worst
    if (errors[worst] <= options.inlier_threshold_px)
      return RobustTriangulatedPoint{std::move(*point), std::move(inliers)};
    if (inliers.size() <= 2) return std::nullopt;
    inliers.erase(inliers.begin() + static_cast<std::ptrdiff_t>(worst));
  }
}

}  // namespace

Eigen::Vector3d RefineReprojection(const std::vector<Observation>& observations,
                                   const Eigen::Vector3d& point_in_world) {
  // Gauss-Newton on the 3x3 normal equations, accumulated view by view (analytic Jacobian).
  Eigen::Vector3d p = point_in_world;
  Eigen::VectorXd r;
  if (!Residuals(observations, p, &r)) return point_in_world;
  double cost = r.squaredNorm();
  for (int iter = 0; iter < 5; ++iter) {
    Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
    Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < observations.size(); ++i) {
      Eigen::Matrix<double, 2, 3> jacobian;
      if (!observations[i].camera->ProjectToPixel(p, &jacobian)) return p;
      normal += jacobian.transpose() * jacobian;
      gradient += jacobian.transpose() * r.segment<2>(2 * i);
    }
    const Eigen::Vector3d delta = normal.ldlt().solve(-gradient);
    if (!delta.allFinite()) return p;
    Eigen::VectorXd r_new;
    if (!Residuals(observations, p + delta, &r_new) || r_new.squaredNorm() > cost) return p;
    p += delta;
    r = r_new;
    const double previous = cost;
    cost = r.squaredNorm();
    if (previous - cost < 1e-12 * (1 + previous)) break;
  }
  return p;
}

std::optional<RobustTriangulatedPoint> TriangulateRobust(
    const std::vector<Observation>& observations, const RobustTriangulationOptions& options) {
  const int n = static_cast<int>(observations.size());
  if (n < 2) return std::nullopt;
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  if (auto everything = TriangulateDlt(observations, options.dlt)) {
    const std::vector<double>& e = everything->reprojection_error_px;
    if (InliersOf(e, options.inlier_threshold_px).size() == static_cast<size_t>(n))
      return Finish(observations, all, options, std::move(everything));
  }
  if (n == 2) return std::nullopt;  // two views that disagree: nothing to vote with

  std::vector<int> best_inliers;
  double best_sum = INFINITY;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const auto pair = TriangulateDlt({observations[i], observations[j]}, options.dlt);
      if (!pair) continue;
      const std::vector<double> errors = Errors(observations, pair->point_in_world);
      std::vector<int> inliers = InliersOf(errors, options.inlier_threshold_px);
      double sum = 0;
      for (int k : inliers) sum += errors[k];
      if (inliers.size() > best_inliers.size() ||
          (inliers.size() == best_inliers.size() && sum < best_sum)) {
        best_inliers = std::move(inliers);
        best_sum = sum;
      }
    }
  }
  if (best_inliers.size() < 2) return std::nullopt;
  // Re-triangulate on the inliers, then take the inliers of that better point.
  const auto refit = TriangulateDlt(Subset(observations, best_inliers), options.dlt);
  if (refit) {
    std::vector<int> inliers =
        InliersOf(Errors(observations, refit->point_in_world), options.inlier_threshold_px);
    if (inliers.size() >= best_inliers.size()) best_inliers = std::move(inliers);
  }
  return Finish(observations, best_inliers, options);
}

}  // namespace mocap
