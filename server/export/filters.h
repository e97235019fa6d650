// Offline clean-up of a take on export (issue 7's offline tools), each only when asked:
// - FillGaps: a gap of at most `max_gap` frames with seen samples on both sides is filled by a
//   cubic Hermite spline (tangents from the neighbouring samples); longer gaps and gaps at the
//   ends stay missing. Returns the mask of filled samples [frame][marker] (C3D writes them with
//   residual 0).
// - LowpassButterworth: zero-phase 2nd-order Butterworth low-pass (bilinear transform, run
//   forward then backward, so 4th-order magnitude and no lag), on each contiguous run of seen
//   samples separately (a gap is never bridged); each run starts from its first sample
//   (steady state), so there is no start-up transient.
// Units: as the take. Threading: pure. Failure: a cut-off at or above Nyquist is an Error.
#pragma once

#include <vector>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

std::vector<std::vector<bool>> FillGaps(MarkerTake* take, int max_gap);
Status LowpassButterworth(MarkerTake* take, double cutoff_hz);
// The filter on one series (exposed for tests).
std::vector<double> ButterworthFiltFilt(const std::vector<double>& x, double cutoff_hz,
                                        double rate_hz);

}  // namespace mocap
