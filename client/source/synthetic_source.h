// The synthetic camera: renders a recorded take (C3D or TRC) through one camera's calibration.
//
// URI: synth:TAKE.c3d|TAKE.trc[?marker_mm=25&noise=0&dropout=0&seed=1&blur=0&pixel_noise=0&wrong=0]
//   marker_mm    physical marker diameter (mm); the disc radius is f * r / depth (px)
//   noise        std dev (px) of a random offset of each drawn marker centre, per frame
//   dropout      probability that a marker is hidden in a frame (occlusion)
//   wrong        fault injection, a test path: probability that a labelled 2D point this client
//                sends is replaced by a wrong one (InjectWrongPoints); the image is unchanged
//   seed         random seed of this camera's noise, dropout and wrong-point draws, used as is
//                (SyntheticViewOptions::seed): give each camera its own (scripts/demo passes
//                seed=k+1 to camera k, and the studio evaluation uses the same seeds)
//   frames       play only the first N frames of the take (0 or absent: all)
//   blur         Gaussian blur sigma (px), 0 = none
//   pixel_noise  additive Gaussian sensor noise std dev (grey levels), 0 = none
// Which markers are drawn where is decided by common/synth/synthetic_view.h
// (ObserveSyntheticFrame), so the studio's evaluation can reproduce every decision.
//
// Frames and units: the take is converted to world metres, Z up (TakeToWorldMetres: mm -> m, a
// Y-up TRC rotated (x, y, z) -> (x, -z, y)); the calibration is used in metres. Pixels as in
// common/camera/camera.h (distorted). Each drawn marker is an 8x8-supersampled anti-aliased
// white disc (RenderDisc) on black, CV_8UC1, of the calibration's image size.
// Frame.sequence = take frame index (0-based); capture_t_ns = steady clock at render.
// Deterministic: the same URI, calibration and frame give the same image (and the same wrong
// points for the same tracked points).
// Threading: bound to one thread. Failure: Open returns an Error naming the URI.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/source/frame_source.h"
#include "client/source/source_uri.h"
#include "common/formats/marker_take.h"
#include "common/protocol/messages.h"
#include "common/synth/synthetic_view.h"

namespace mocap {

// Fault injection (a test path, off by default): a 2D tracker whose label landed on clutter or on
// a neighbour's blob. With probability `probability`, a labelled point (marker_index >= 0) is
// replaced by one with the same label and area, moved in a random direction by a distance
// uniform in [min_px, max_px]. Every draw is a pure function of (seed, frame sequence, label).
struct WrongPointOptions {
  double probability = 0;
  double min_px = 3;
  double max_px = 30;
  uint64_t seed = 1;
};

// Replaces the chosen labelled points of `points` (frame `sequence`) in place and returns how
// many. A moved point that would leave the width x height image goes the other way instead (the
// same distance), and is clamped into the image when that leaves it too (a corner). Pure.
int InjectWrongPoints(const WrongPointOptions& options, uint64_t sequence, int width, int height,
                      std::vector<protocol::Point2D>* points);

struct SyntheticSourceOptions {
  SyntheticViewOptions view;  // marker size, noise, dropout, seed
  WrongPointOptions wrong;    // seed: view.seed
  double blur_sigma_px = 0;
  double pixel_noise = 0;  // grey levels
  int max_frames = 0;      // 0: the whole take
};

class SyntheticSource : public FrameSource {
 public:
  // `uri` is a parsed synth: URI; reads the take and checks the options.
  static StatusOr<std::unique_ptr<SyntheticSource>> Open(const SourceUri& uri,
                                                         const Camera& calibration);
  // From a take already in world metres (TakeToWorldMetres): for tests and benchmarks.
  SyntheticSource(MarkerTake take_in_world_m, const Camera& calibration,
                  const SyntheticSourceOptions& options, std::string description);

  ReadResult Read(Frame* frame, std::string* error) override;
  std::string Describe() const override { return description_; }
  int width() const override { return camera_m_.image_width; }
  int height() const override { return camera_m_.image_height; }
  double frame_rate_hz() const override { return take_.frame_rate_hz; }
  // Markers whose true (noise-free) projection in frame 0 is in front of the camera and inside
  // the image, whatever the dropout draw, with their take names, in take order.
  std::optional<std::vector<NamedPixel>> TrueInitialMarkers() const override;
  std::vector<std::string> MarkerNames() const override { return take_.marker_names; }
  std::vector<std::optional<Eigen::Vector2d>> TruePixels() const override;
  // wrong=P: InjectWrongPoints on the frame about to be sent, counted.
  void InjectFaults(protocol::Frame2D* frame) override;
  // "wrong=0.05: 612 of 12040 labelled points replaced (3-30 px off)"; empty when wrong=0.
  std::string FaultSummary() const override;

  // Ground truth of a frame (one entry per take marker, in take order): true pixel, drawn
  // pixel, radius and whether it was drawn. Pure: any frame, any order.
  std::vector<SyntheticMarkerView> Truth(int frame) const;
  // Truth of the frame returned by the last successful Read (empty before the first).
  const std::vector<SyntheticMarkerView>& LastTruth() const { return last_truth_; }
  // Renders frame `frame` (0-based) without advancing the source.
  cv::Mat Render(int frame) const;
  int frame_count() const { return take_.frame_count(); }
  const MarkerTake& take_in_world_m() const { return take_; }
  const SyntheticSourceOptions& options() const { return options_; }

 private:
  cv::Mat RenderViews(const std::vector<SyntheticMarkerView>& views, int frame) const;

  MarkerTake take_;  // world metres, Z up
  Camera camera_m_;
  SyntheticSourceOptions options_;
  std::string description_;
  int next_frame_ = 0;
  std::vector<SyntheticMarkerView> last_truth_;
  uint64_t labelled_points_seen_ = 0;  // by InjectFaults
  uint64_t wrong_points_injected_ = 0;
};

}  // namespace mocap
