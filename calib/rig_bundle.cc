#include "calib/rig_bundle.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

namespace mocap::calib {
namespace {

template <typename T>
void TransformPoint(const T* pose, const T* in, T* out) {
  ceres::AngleAxisRotatePoint(pose, in, out);
  out[0] += pose[3];
  out[1] += pose[4];
  out[2] += pose[5];
}

template <typename T>
void Project(const T* k, const T* cam_from_ref, const T* ref_from_board, const T* point_in_board,
             T* pixel) {
  T in_ref[3], in_cam[3];
  TransformPoint(ref_from_board, point_in_board, in_ref);
  TransformPoint(cam_from_ref, in_ref, in_cam);
  const T x = in_cam[0] / in_cam[2], y = in_cam[1] / in_cam[2];
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k[4] + r2 * (k[5] + r2 * k[8]));
  const T xd = x * radial + T(2) * k[6] * x * y + k[7] * (r2 + T(2) * x * x);
  const T yd = y * radial + k[6] * (r2 + T(2) * y * y) + T(2) * k[7] * x * y;
  pixel[0] = k[0] * xd + k[2];
  pixel[1] = k[1] * yd + k[3];
}

struct CornerResidual {
  double u, v, x_px, y_px;
  template <typename T>
  bool operator()(const T* k, const T* cam_from_ref, const T* ref_from_board, T* residual) const {
    const T point[3] = {T(u), T(v), T(0)};
    T pixel[2];
    Project(k, cam_from_ref, ref_from_board, point, pixel);
    residual[0] = pixel[0] - T(x_px);
    residual[1] = pixel[1] - T(y_px);
    return true;
  }
};

}  // namespace

PoseParams PoseFromIsometry(const Eigen::Isometry3d& pose) {
  const Eigen::AngleAxisd aa(pose.linear());
  const Eigen::Vector3d r = aa.axis() * aa.angle();
  return {r.x(), r.y(), r.z(), pose.translation().x(), pose.translation().y(),
          pose.translation().z()};
}

Eigen::Isometry3d IsometryFromPose(const PoseParams& p) {
  const Eigen::Vector3d r(p[0], p[1], p[2]);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  if (r.norm() > 0) out.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  out.translation() = Eigen::Vector3d(p[3], p[4], p[5]);
  return out;
}

cv::Point2d ProjectBoardPoint(const IntrinsicParams& k, const PoseParams& cam_from_ref,
                              const PoseParams& ref_from_board, double u, double v) {
  const double point[3] = {u, v, 0};
  double pixel[2];
  Project(k.data(), cam_from_ref.data(), ref_from_board.data(), point, pixel);
  return {pixel[0], pixel[1]};
}

bool RunBundleAdjustment(const std::vector<RigCameraInput>& inputs, const BoardSpec& board,
                         const RigOptions& options, BundleProblem* bp, std::string* report) {
  ceres::Problem problem;
  const std::vector<cv::Point3f> object = BoardObjectPoints(board);
  for (size_t c = 0; c < inputs.size(); ++c) {
    for (size_t m = 0; m < inputs[c].views.size(); ++m) {
      if (!inputs[c].views[m] || !bp->ref_from_board[m]) continue;
      const std::vector<cv::Point2f>& corners = inputs[c].views[m]->corners_px;
      for (size_t i = 0; i < corners.size(); ++i) {
        auto* cost = new ceres::AutoDiffCostFunction<CornerResidual, 2, 9, 6, 6>(
            new CornerResidual{object[i].x, object[i].y, corners[i].x, corners[i].y});
        problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_px),
                                 bp->intrinsics[c].data(), bp->cam_from_ref[c].data(),
                                 bp->ref_from_board[m]->data());
      }
    }
  }
  problem.SetParameterBlockConstant(bp->cam_from_ref[0].data());
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;  // small reduced camera system
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = options.threads;
  solver.function_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  solver.gradient_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (report != nullptr) *report = summary.BriefReport();
  return summary.IsSolutionUsable();
}

}  // namespace mocap::calib
