// Offline clean-up of a take on export (issue 7's offline tools), each only when asked:
// - FillGaps: a gap of at most `max_gap` frames with seen samples on both sides is filled by a
//   cubic Hermite spline (tangents from the neighbouring samples); longer gaps and gaps at the
//   ends stay missing. Returns the mask of filled samples [frame][marker] (C3D writes them with
//   residual 0).
// - LowpassButterworth: zero-phase 2nd-order Butterworth low-pass (bilinear transform, run
//   forward then backward, so 4th-order magnitude and no lag), on each contiguous run of seen
//   samples separately (a gap is never bridged); each run starts from its first sample
//   (steady state), so there is no start-up transient.
// - One-Euro filter (Casiez, Roussel, Vogel, CHI 2012), live (mocap-server --filter one-euro)
//   and offline (mocap-export --one-euro): a first-order low-pass whose cut-off rises with the
//   speed, cutoff_hz = min_cutoff_hz + beta * |v|, v the marker's velocity (m/s, low-passed at
//   d_cutoff_hz), so a still marker's jitter is smoothed and a fast one keeps little lag. One
//   filter per marker on the 3D point (one cut-off for its three coordinates, from its speed). A
//   marker that goes missing resets its filter: it restarts, unfiltered, at its next sample.
// Units: as the take (the One-Euro speed in m/s whatever the take's units: beta is in Hz per m/s).
// Threading: pure functions; a filter object belongs to one thread. Failure: a cut-off at or
// above Nyquist is an Error; a non-increasing time repeats the last output.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "common/formats/marker_take.h"
#include "common/util/one_euro.h"
#include "common/util/status.h"
#include "server/frame3d.h"

namespace mocap {

std::vector<std::vector<bool>> FillGaps(MarkerTake* take, int max_gap);
Status LowpassButterworth(MarkerTake* take, double cutoff_hz);
// The filter on one series (exposed for tests).
std::vector<double> ButterworthFiltFilt(const std::vector<double>& x, double cutoff_hz,
                                        double rate_hz);

struct MarkerOneEuroOptions {
  double min_cutoff_hz = 2.0;  // cut-off of a still marker
  double beta = 200.0;         // Hz of cut-off per m/s of speed
  double d_cutoff_hz = 1.0;    // cut-off of the velocity estimate
};

// "MIN_CUTOFF,BETA" (e.g. "2,200", the defaults); MIN_CUTOFF > 0, BETA >= 0. Error names the text.
StatusOr<MarkerOneEuroOptions> ParseOneEuroParameters(const std::string& text);
// mocap-server --filter: "none", "one-euro" (defaults) or "one-euro:MIN_CUTOFF,BETA".
StatusOr<std::optional<MarkerOneEuroOptions>> ParseLiveFilter(const std::string& spec);
// "One-Euro (min cut-off 2 Hz, beta 200 Hz per m/s, velocity cut-off 1 Hz)".
std::string DescribeOneEuro(const MarkerOneEuroOptions& options);

// One marker's filter: common/util/one_euro.h on its position in metres, one cut-off from the
// 3D speed (client/face/one_euro.h is the per-coordinate 2D one of the facial mode; the names
// differ so that a program linking both libraries has one definition of each class).
class MarkerOneEuroFilter : public OneEuro<3> {
 public:
  explicit MarkerOneEuroFilter(MarkerOneEuroOptions o = {})
      : OneEuro<3>({o.min_cutoff_hz, o.beta, o.d_cutoff_hz}) {}
};

// The live filter: one MarkerOneEuroFilter per marker, fed each Frame3D in order.
class LiveMarkerFilter {
 public:
  explicit LiveMarkerFilter(MarkerOneEuroOptions options) : options_(options) {}
  // Replaces every seen marker's position by its filtered one; a missing marker resets its filter.
  // `capture_t_ns`: the frame's capture time (any steady clock; the pipeline passes its views'
  // mean capture time).
  void Apply(Frame3D* frame, int64_t capture_t_ns);

 private:
  MarkerOneEuroOptions options_;
  std::vector<MarkerOneEuroFilter> filters_;  // by marker index
};

// Offline: every marker of the take, times frame / rate. Error when the take has no rate.
Status OneEuroTake(MarkerTake* take, const MarkerOneEuroOptions& options);

}  // namespace mocap
