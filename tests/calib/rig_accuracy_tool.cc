// Measures the rig calibration against known truth on a rendered rig larger than the ctest's
// (not a test; prints figures for the docs and the issue note):
//   build/tests/calib_rig_accuracy [CAMERAS=4] [POSES=20] [SQUARE_M=0.06] [OUT_DIR]
// With OUT_DIR, also writes the rendered images (OUT_DIR/camI/poseNN.png) and the true rig
// (OUT_DIR/truth/camI.yaml), so `mocap-calib rig` can be run on them.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "common/camera/camera_io.h"
#include "tests/calib/rendered_rig.h"

using namespace mocap;
using namespace mocap::calib;

namespace {

void WriteImages(const std::string& dir, int cameras, int poses, const BoardSpec& board,
                 const testing::RenderedRig& rig) {
  // The images themselves are written by MakeRenderedRig; here the truth.
  for (int c = 0; c < cameras; ++c) {
    const std::string cam_dir = dir + "/cam" + std::to_string(c);
    std::filesystem::create_directories(cam_dir);
    std::filesystem::create_directories(dir + "/truth");
    (void)WriteCameraFile(dir + "/truth/cam" + std::to_string(c) + ".yaml", rig.truth[c]);
  }
  (void)poses;
  (void)board;
}

}  // namespace

int main(int argc, char** argv) {
  const int cameras = argc > 1 ? std::atoi(argv[1]) : 4;
  const int poses = argc > 2 ? std::atoi(argv[2]) : 20;
  const double square = argc > 3 ? std::atof(argv[3]) : 0.06;
  const std::string out_dir = argc > 4 ? argv[4] : "";
  const BoardSpec board{9, 6, square};
  testing::RenderedRig rig = testing::MakeRenderedRig(cameras, poses, board, 1.2, 3, {},
                                                      out_dir.empty() ? "" : out_dir);
  if (!out_dir.empty()) WriteImages(out_dir, cameras, poses, board, rig);
  std::printf("%d cameras, %d poses, board 9x6 x %.3f m: board found in %d of %d views\n",
              cameras, poses, square, rig.detections, cameras * poses);
  auto result = CalibrateRig(rig.inputs, board);
  if (!result) {
    std::printf("failed: %s\n", result.error().c_str());
    return 1;
  }
  std::printf("reprojection RMS %.4f px; triangulated corners vs board: RMS %.3f mm, max %.3f mm\n",
              result->rms_px, result->accuracy.rms_mm, result->accuracy.max_mm);
  double worst_f = 0, worst_rot = 0, worst_c = 0;
  const Camera& e0 = result->cameras[0].camera.camera;
  for (int i = 0; i < cameras; ++i) {
    const Camera& e = result->cameras[i].camera.camera;
    const Camera& t = rig.truth[i];
    const double df = 100 * std::max(std::abs(e.intrinsics.fx / t.intrinsics.fx - 1),
                                     std::abs(e.intrinsics.fy / t.intrinsics.fy - 1));
    const double rot = testing::AngleDeg(testing::RelativeRotation(e, e0),
                                         testing::RelativeRotation(t, rig.truth[0]));
    const double dc = 1000 * (testing::CentreInCam0(e, e0) - testing::CentreInCam0(t, rig.truth[0])).norm();
    std::printf("cam%d  rms %.4f px  focal error %.3f%%  cx %+.2f cy %+.2f px  rotation error %.3f deg  centre error %.2f mm\n",
                i, result->cameras[i].rms_px, df, e.intrinsics.cx - t.intrinsics.cx,
                e.intrinsics.cy - t.intrinsics.cy, rot, dc);
    worst_f = std::max(worst_f, df), worst_rot = std::max(worst_rot, rot), worst_c = std::max(worst_c, dc);
  }
  std::printf("worst: focal %.3f%%, rotation %.3f deg, centre %.2f mm (targets 0.5%%, 0.2 deg, 5 mm)\n",
              worst_f, worst_rot, worst_c);
  return 0;
}
