#include "calib/rig.h"

#include <Eigen/Geometry>
#include <cmath>
#include <deque>
#include <limits>

#include "calib/extrinsic.h"
#include "calib/rig_bundle.h"
#include "common/geometry/triangulation.h"

namespace mocap::calib {
namespace {

Eigen::Isometry3d PoseOfView(const ViewResult& v) {
  const PoseParams p = {v.rvec_cam_from_board[0], v.rvec_cam_from_board[1],
                        v.rvec_cam_from_board[2], v.t_cam_from_board_m[0],
                        v.t_cam_from_board_m[1],  v.t_cam_from_board_m[2]};
  return IsometryFromPose(p);
}

// Mean of rigid transforms: quaternions summed with aligned signs, translations averaged.
Eigen::Isometry3d MeanPose(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  const Eigen::Quaterniond q0(poses[0].linear());
  for (const Eigen::Isometry3d& p : poses) {
    Eigen::Quaterniond q(p.linear());
    if (q.dot(q0) < 0) q.coeffs() *= -1;
    q_sum += q.coeffs();
    t_sum += p.translation();
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q_sum.normalized()).toRotationMatrix();
  out.translation() = t_sum / static_cast<double>(poses.size());
  return out;
}

// cam_from_board per camera and moment from each camera's own calibration.
using ViewPoses = std::vector<std::vector<std::optional<Eigen::Isometry3d>>>;

// Places every camera relative to camera 0, breadth first over shared moments.
StatusOr<std::vector<Eigen::Isometry3d>> InitialCamFromRef(
    const std::vector<RigCameraInput>& inputs, const ViewPoses& cam_from_board) {
  const size_t n = inputs.size(), moments = inputs[0].views.size();
  std::vector<std::optional<Eigen::Isometry3d>> placed(n);
  placed[0] = Eigen::Isometry3d::Identity();
  std::deque<size_t> queue = {0};
  while (!queue.empty()) {
    const size_t a = queue.front();
    queue.pop_front();
    for (size_t b = 0; b < n; ++b) {
      if (placed[b]) continue;
      std::vector<Eigen::Isometry3d> b_from_a;
      for (size_t m = 0; m < moments; ++m)
        if (cam_from_board[a][m] && cam_from_board[b][m])
          b_from_a.push_back(*cam_from_board[b][m] * cam_from_board[a][m]->inverse());
      if (b_from_a.empty()) continue;
      placed[b] = MeanPose(b_from_a) * *placed[a];
      queue.push_back(b);
    }
  }
  std::vector<Eigen::Isometry3d> out;
  for (size_t c = 0; c < n; ++c) {
    if (!placed[c])
      return Error{"camera '" + inputs[c].name +
                   "' never saw the board at the same moment as the other cameras"};
    out.push_back(*placed[c]);
  }
  return out;
}

Camera CameraFromParams(const IntrinsicParams& k, cv::Size size,
                        const Eigen::Isometry3d& cam_from_world) {
  Camera cam;
  cam.image_width = size.width;
  cam.image_height = size.height;
  cam.intrinsics = {k[0], k[1], k[2], k[3], 0};
  cam.distortion = {k[4], k[5], k[6], k[7], k[8]};
  cam.rotation_cam_from_world = cam_from_world.linear();
  cam.translation_cam_from_world = cam_from_world.translation();
  return cam;
}

// Per-camera and per-view RMS after the adjustment; the worst view.
void MeasureResiduals(const std::vector<RigCameraInput>& inputs, const BoardSpec& board,
                      const BundleProblem& bp, RigResult* result) {
  const std::vector<cv::Point3f> object = BoardObjectPoints(board);
  double all_sum = 0, worst = -1;
  size_t all_count = 0;
  for (size_t c = 0; c < inputs.size(); ++c) {
    RigCameraResult& cr = result->cameras[c];
    double cam_sum = 0;
    size_t cam_count = 0;
    cr.view_rms_px.assign(inputs[c].views.size(), std::numeric_limits<double>::quiet_NaN());
    for (size_t m = 0; m < inputs[c].views.size(); ++m) {
      if (!inputs[c].views[m]) continue;
      const std::vector<cv::Point2f>& detected = inputs[c].views[m]->corners_px;
      std::vector<cv::Point2f> reprojected;
      for (const cv::Point3f& p : object)
        reprojected.emplace_back(ProjectBoardPoint(bp.intrinsics[c], bp.cam_from_ref[c],
                                                   *bp.ref_from_board[m], p.x, p.y));
      const double rms = ViewRmsPx(detected, reprojected);
      cr.view_rms_px[m] = rms;
      cam_sum += rms * rms * detected.size();
      cam_count += detected.size();
      if (rms > worst) {
        worst = rms;
        result->worst_camera = static_cast<int>(c);
        result->worst_moment = static_cast<int>(m);
        result->worst_detected_px = detected;
        result->worst_reprojected_px = reprojected;
      }
    }
    cr.rms_px = cam_count ? std::sqrt(cam_sum / cam_count) : 0;
    all_sum += cam_sum;
    all_count += cam_count;
  }
  result->rms_px = all_count ? std::sqrt(all_sum / all_count) : 0;
}

}  // namespace

RigAccuracy MeasureRigAccuracy(const std::vector<RigCameraInput>& inputs,
                               const std::vector<Camera>& cameras, const BoardSpec& board) {
  RigAccuracy acc;
  const std::vector<cv::Point3f> object = BoardObjectPoints(board);
  double sum_sq = 0;
  const TriangulationOptions tri_options{0.5};
  for (size_t m = 0; m < inputs[0].views.size(); ++m) {
    std::vector<size_t> seen;
    for (size_t c = 0; c < inputs.size(); ++c)
      if (inputs[c].views[m]) seen.push_back(c);
    if (seen.size() < 2) continue;
    Eigen::Matrix3Xd in_board(3, object.size()), triangulated(3, object.size());
    int good = 0;
    for (size_t i = 0; i < object.size(); ++i) {
      std::vector<Observation> obs;
      for (size_t c : seen) {
        const cv::Point2f p = inputs[c].views[m]->corners_px[i];
        obs.push_back({&cameras[c], Eigen::Vector2d(p.x, p.y)});
      }
      const auto point = TriangulateDlt(obs, tri_options);
      if (!point) continue;
      in_board.col(good) = Eigen::Vector3d(object[i].x, object[i].y, 0);
      triangulated.col(good) = point->point_in_world;
      ++good;
    }
    if (good < 4) continue;
    const Eigen::Matrix4d fit = Eigen::umeyama(in_board.leftCols(good), triangulated.leftCols(good), false);
    for (int i = 0; i < good; ++i) {
      const Eigen::Vector3d fitted = fit.topLeftCorner<3, 3>() * in_board.col(i) + fit.topRightCorner<3, 1>();
      const double e_mm = 1000.0 * (fitted - triangulated.col(i)).norm();
      sum_sq += e_mm * e_mm;
      acc.max_mm = std::max(acc.max_mm, e_mm);
    }
    acc.points += good;
    ++acc.moments;
  }
  acc.rms_mm = acc.points ? std::sqrt(sum_sq / acc.points) : 0;
  return acc;
}

StatusOr<RigResult> CalibrateRig(const std::vector<RigCameraInput>& inputs,
                                 const BoardSpec& board, const RigOptions& options) {
  if (inputs.size() < 2) return Error{"a rig needs at least 2 cameras"};
  const size_t moments = inputs[0].views.size();
  for (const RigCameraInput& in : inputs)
    if (in.views.size() != moments) return Error{"camera '" + in.name + "': view count differs"};
  RigResult result;
  BundleProblem bp;
  ViewPoses cam_from_board(inputs.size());
  for (const RigCameraInput& in : inputs) {
    std::vector<BoardView> views;
    std::vector<size_t> moment_of_view;
    for (size_t m = 0; m < moments; ++m)
      if (in.views[m]) views.push_back(*in.views[m]), moment_of_view.push_back(m);
    auto intr = CalibrateIntrinsics(views, board, in.image_size, options.intrinsic);
    if (!intr) return Error{"camera '" + in.name + "': " + intr.error()};
    const Camera& c = intr->camera;
    bp.intrinsics.push_back({c.intrinsics.fx, c.intrinsics.fy, c.intrinsics.cx, c.intrinsics.cy,
                             c.distortion.k1, c.distortion.k2, c.distortion.p1, c.distortion.p2,
                             c.distortion.k3});
    auto& poses = cam_from_board[&in - inputs.data()];
    poses.resize(moments);
    for (size_t v = 0; v < views.size(); ++v) poses[moment_of_view[v]] = PoseOfView(intr->views[v]);
    RigCameraResult cr;
    cr.camera.name = in.name;
    cr.initial_rms_px = intr->rms_px;
    result.cameras.push_back(cr);
  }
  auto cam_from_ref = InitialCamFromRef(inputs, cam_from_board);
  if (!cam_from_ref) return Error{cam_from_ref.error()};
  for (const Eigen::Isometry3d& p : *cam_from_ref) bp.cam_from_ref.push_back(PoseFromIsometry(p));
  bp.ref_from_board.resize(moments);
  for (size_t m = 0; m < moments; ++m)
    for (size_t c = 0; c < inputs.size() && !bp.ref_from_board[m]; ++c)
      if (cam_from_board[c][m])
        bp.ref_from_board[m] = PoseFromIsometry((*cam_from_ref)[c].inverse() * *cam_from_board[c][m]);
  std::string report;
  if (!RunBundleAdjustment(inputs, board, options, &bp, &report))
    return Error{"bundle adjustment failed: " + report};

  // World frame.
  Eigen::Isometry3d ref_from_world = Eigen::Isometry3d::Identity();
  if (options.world == RigOptions::World::kBoard) {
    size_t m0 = 0;
    while (m0 < moments && !inputs[0].views[m0]) ++m0;
    result.world_moment = static_cast<int>(m0);
    Eigen::Isometry3d board_from_world = Eigen::Isometry3d::Identity();
    const cv::Matx33d f = WorldFromBoardRotation();  // its own inverse
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) board_from_world.linear()(i, j) = f(i, j);
    ref_from_world = IsometryFromPose(*bp.ref_from_board[m0]) * board_from_world;
  }
  std::vector<Camera> cameras;
  for (size_t c = 0; c < inputs.size(); ++c) {
    cameras.push_back(CameraFromParams(bp.intrinsics[c], inputs[c].image_size,
                                       IsometryFromPose(bp.cam_from_ref[c]) * ref_from_world));
  }
  result.world_from_board.resize(moments);
  for (size_t m = 0; m < moments; ++m)
    if (bp.ref_from_board[m])
      result.world_from_board[m] = ref_from_world.inverse() * IsometryFromPose(*bp.ref_from_board[m]);
  MeasureResiduals(inputs, board, bp, &result);
  for (size_t c = 0; c < inputs.size(); ++c) {
    cameras[c].rms_px = result.cameras[c].rms_px;
    result.cameras[c].camera.camera = cameras[c];
  }
  result.accuracy = MeasureRigAccuracy(inputs, cameras, board);
  return result;
}

}  // namespace mocap::calib
