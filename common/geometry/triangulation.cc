#include "common/geometry/triangulation.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>

namespace mocap {

namespace {

// Unit rays from each camera centre to the point, each normalised once.
std::vector<Eigen::Vector3d> RaysToPoint(const std::vector<const Camera*>& cameras,
                                         const Eigen::Vector3d& point_in_world) {
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(cameras.size());
  for (const Camera* camera : cameras) {
    rays.push_back((point_in_world - camera->CenterInWorld()).normalized());
  }
  return rays;
}

}  // namespace

double MaxRayAngleDeg(const std::vector<const Camera*>& cameras,
                      const Eigen::Vector3d& point_in_world) {
  const std::vector<Eigen::Vector3d> rays = RaysToPoint(cameras, point_in_world);
  double max_angle = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    for (size_t j = i + 1; j < rays.size(); ++j) {
      max_angle =
          std::max(max_angle, std::atan2(rays[i].cross(rays[j]).norm(), rays[i].dot(rays[j])));
    }
  }
  return max_angle * 180.0 / M_PI;
}

bool RaysSpanAtLeastDeg(const std::vector<const Camera*>& cameras,
                        const Eigen::Vector3d& point_in_world, double min_angle_deg) {
  if (min_angle_deg <= 0) return true;
  const std::vector<Eigen::Vector3d> rays = RaysToPoint(cameras, point_in_world);
  // Two unit rays are at least min_angle apart when their dot product is at most its cosine.
  const double max_cos = std::cos(min_angle_deg * M_PI / 180.0);
  for (size_t i = 0; i < rays.size(); ++i) {
    for (size_t j = i + 1; j < rays.size(); ++j) {
      if (rays[i].dot(rays[j]) <= max_cos) return true;
    }
  }
  return false;
}

std::optional<TriangulatedPoint> TriangulateDlt(const std::vector<Observation>& observations,
                                                const TriangulationOptions& options) {
  const int n = static_cast<int>(observations.size());
  if (n < 2) return std::nullopt;
  Eigen::Matrix<double, Eigen::Dynamic, 4> a(2 * n, 4);
  std::vector<const Camera*> cameras;
  cameras.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Observation& obs = observations[i];
    if (obs.camera == nullptr) return std::nullopt;
    const auto normalized = obs.camera->NormalizedFromPixel(obs.pixel);
    if (!normalized) return std::nullopt;
    const Matrix34d rt = obs.camera->CamFromWorld();
    a.row(2 * i) = normalized->x() * rt.row(2) - rt.row(0);
    a.row(2 * i + 1) = normalized->y() * rt.row(2) - rt.row(1);
    cameras.push_back(obs.camera);
  }
  for (int r = 0; r < a.rows(); ++r) {
    const double norm = a.row(r).norm();
    if (!(norm > 0)) return std::nullopt;
    a.row(r) /= norm;
  }
  // A = QR: A's null vector is R's (4x4), whose SVD is fixed-size and cheap (what a QR
  // preconditioner inside JacobiSVD would do, without the dynamic-size work).
  Eigen::Matrix4d r = Eigen::Matrix4d::Zero();
  if (n == 2) {
    r = a;
  } else {
    const Eigen::HouseholderQR<Eigen::Matrix<double, Eigen::Dynamic, 4>> qr(a);
    r = qr.matrixQR().topRows<4>().triangularView<Eigen::Upper>();
  }
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(r, Eigen::ComputeFullV);
  const Eigen::Vector4d x = svd.matrixV().col(3);
  // A point at (or numerically near) infinity: w negligible against the scene's scale.
  if (!x.allFinite() || std::abs(x[3]) < 1e-12 * x.head<3>().norm()) return std::nullopt;
  const Eigen::Vector3d point = x.head<3>() / x[3];

  if (!RaysSpanAtLeastDeg(cameras, point, options.min_angle_deg)) return std::nullopt;

  TriangulatedPoint out;
  out.point_in_world = point;
  out.reprojection_error_px.reserve(n);
  double sum_sq = 0;
  for (const Observation& obs : observations) {
    const auto projected = obs.camera->ProjectToPixel(point);
    if (!projected) return std::nullopt;  // behind this camera
    const double err = (*projected - obs.pixel).norm();
    out.reprojection_error_px.push_back(err);
    sum_sq += err * err;
  }
  out.rms_reprojection_error_px = std::sqrt(sum_sq / n);
  return out;
}

}  // namespace mocap
