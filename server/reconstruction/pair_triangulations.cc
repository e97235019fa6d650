#include "server/reconstruction/pair_triangulations.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/geometry/triangulation.h"

namespace mocap {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& t) {
  Eigen::Matrix3d s;
  s << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  return s;
}

// The Sampson distance of normalized points xa, xb under `essential_b_from_a`, times focal_px.
double SampsonPx(const Eigen::Matrix3d& essential_b_from_a, double focal_px,
                 const Eigen::Vector2d& xa, const Eigen::Vector2d& xb) {
  const Eigen::Vector3d ha = xa.homogeneous(), hb = xb.homogeneous();
  const Eigen::Vector3d line_in_b = essential_b_from_a * ha;
  const Eigen::Vector3d line_in_a = essential_b_from_a.transpose() * hb;
  const double algebraic = hb.dot(line_in_b);
  const double gradient_sq = line_in_b.head<2>().squaredNorm() + line_in_a.head<2>().squaredNorm();
  if (gradient_sq <= 0)
    return 0;  // degenerate (a camera centre on the other's ray): let DLT decide
  return std::abs(algebraic) / std::sqrt(gradient_sq) * focal_px;
}

}  // namespace

PairTriangulations::PairTriangulations(std::vector<ViewPoints> views, double max_rms_px)
    : views_(std::move(views)),
      max_rms_px_(max_rms_px),
      normalized_(views_.size()),
      normalized_done_(views_.size()),
      pairs_(views_.size() * views_.size()) {
  for (size_t v = 0; v < views_.size(); ++v) {
    normalized_[v].resize(views_[v].points->size());
    normalized_done_[v].assign(views_[v].points->size(), false);
  }
}

const std::optional<Eigen::Vector2d>& PairTriangulations::Normalized(size_t v, int p) {
  if (!normalized_done_[v][p]) {
    const auto& point = (*views_[v].points)[p];
    normalized_[v][p] = views_[v].camera->NormalizedFromPixel(Eigen::Vector2d(point.x, point.y));
    normalized_done_[v][p] = true;
  }
  return normalized_[v][p];
}

PairTriangulations::Pair& PairTriangulations::PairOf(size_t a, size_t b) {
  Pair& pair = pairs_[a * views_.size() + b];
  if (pair.ready) return pair;
  const Camera& ca = *views_[a].camera;
  const Camera& cb = *views_[b].camera;
  const Eigen::Matrix3d b_from_a =
      cb.rotation_cam_from_world * ca.rotation_cam_from_world.transpose();
  const Eigen::Vector3d t =
      cb.translation_cam_from_world - b_from_a * ca.translation_cam_from_world;
  pair.essential_b_from_a = Skew(t) * b_from_a;
  pair.focal_px =
      std::min({ca.intrinsics.fx, ca.intrinsics.fy, cb.intrinsics.fx, cb.intrinsics.fy});
  pair.entries.resize(views_[a].points->size());
  pair.ready = true;
  return pair;
}

std::optional<Eigen::Vector3d> PairTriangulations::Get(size_t a, int pa, size_t b, int pb) {
  if (a > b) {
    std::swap(a, b);
    std::swap(pa, pb);
  }
  Pair& pair = PairOf(a, b);
  std::vector<Entry>& row = pair.entries[pa];
  if (row.empty()) row.resize(views_[b].points->size());
  Entry& entry = row[pb];
  if (entry.state == State::kUnknown) {
    entry.state = State::kRejected;
    const auto& xa = Normalized(a, pa);
    const auto& xb = Normalized(b, pb);
    if (xa && xb &&
        SampsonPx(pair.essential_b_from_a, pair.focal_px, *xa, *xb) <=
            kEpipolarMargin * std::sqrt(2.0) * max_rms_px_) {
      const auto& A = (*views_[a].points)[pa];
      const auto& B = (*views_[b].points)[pb];
      ++dlt_count_;
      const auto dlt = TriangulateDlt({{views_[a].camera, Eigen::Vector2d(A.x, A.y)},
                                       {views_[b].camera, Eigen::Vector2d(B.x, B.y)}});
      if (dlt && dlt->rms_reprojection_error_px <= max_rms_px_) {
        entry.state = State::kAccepted;
        entry.point = dlt->point_in_world;
      }
    }
  }
  if (entry.state != State::kAccepted) return std::nullopt;
  return entry.point;
}

}  // namespace mocap
