// Snapshots: one 3D frame (of the live server or of a recorded take) rendered off-screen
// (OSMesa, no display needed) through a view, to an image or a PNG file. This is the API that
// `mocap-export TAKE --snapshot FRAME [--view free|CAMERA] -o F.png` and the server's
// `--snapshot-every N` use.
//
// Units and frames: Frame3D positions in metres, world Z up; cameras in any units (converted to
// metres here); a take's positions in the take's units (FrameFromTake converts, Y-up takes are
// turned Z up). Image size: `width_px` x `height_px`, or 0 x 0 for the view camera's own image
// size (the free view then uses 1280x720).
// Threading: Snapshotter is bound to the thread that created it; the free functions create a
// renderer per call (about 10 ms of set-up) and may be called from any one thread at a time.
// Failure: an Error naming the view ("--view cam9: no such camera (have: free cam0 cam1)"), the
// size, or the file that could not be written.
#pragma once

#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common/camera/camera_io.h"
#include "common/formats/marker_take.h"
#include "common/markers/marker_set.h"
#include "common/util/status.h"
#include "server/frame3d.h"
#include "server/render/offscreen_renderer.h"
#include "server/render/scene.h"
#include "server/render/view.h"

namespace mocap {

struct SnapshotOptions {
  int width_px = 0, height_px = 0;  // 0 x 0: the view camera's image size (free: 1280x720)
  bool show_names = true;
  double low_quality_px = 2.0;  // markers with a larger reprojection RMS are drawn red
  HudInfo hud;                  // markers and view name are filled in from the frame
};

// "WxH" (e.g. "1280x720") -> size; Error naming the flag text otherwise.
StatusOr<cv::Size> ParseSnapshotSize(const std::string& text);
// Cameras of a rig (any units) as scene cameras in metres.
std::vector<SceneCamera> SceneCameras(const std::vector<NamedCamera>& cameras);
// Frame `index` (0-based) of a take as a Frame3D in metres, Z up (NaN -> missing).
StatusOr<Frame3D> FrameFromTake(const MarkerTake& take, int index);

// Renders many snapshots with one off-screen context per size.
class Snapshotter {
 public:
  // Renders `scene` through `view_name` ("free" or a camera of scene.cameras).
  StatusOr<cv::Mat> Render(Scene scene, const std::string& view_name, int width_px,
                           int height_px);

 private:
  std::map<std::pair<int, int>, std::unique_ptr<OffscreenRenderer>> renderers_;
};

StatusOr<cv::Mat> RenderFrameSnapshot(const Frame3D& frame,
                                      const std::optional<MarkerSet>& marker_set,
                                      const std::vector<NamedCamera>& cameras,
                                      const std::string& view_name,
                                      const SnapshotOptions& options = {});
// The same, written to `png_path` atomically.
Status WriteFrameSnapshot(const std::string& png_path, const Frame3D& frame,
                          const std::optional<MarkerSet>& marker_set,
                          const std::vector<NamedCamera>& cameras, const std::string& view_name,
                          const SnapshotOptions& options = {});
// Encodes `image` as PNG and writes it atomically.
Status WritePng(const std::string& png_path, const cv::Mat& image);

}  // namespace mocap
