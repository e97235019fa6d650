// Export of a recorded take: reads the take folder's journal (up to its last good record),
// re-processes every frame group with the server's own code, as the pipeline does
// (reconstruction/group_reconstructor.h), and writes TRC, C3D, BVH or CSV.
//
// Rows: seq sync: one row per sequence number from the first group to the last; time sync: one
// row per frame period from the first group's time. A marker missing in a row (or a row no group
// landed in) is NaN, written as each format's "missing". first_frame: first sequence + 1 (seq)
// or 1 (time). Frame rate: the server's --rate when it had one, else its estimate in the journal
// (rounded to whole Hz within 1 %).
// Units and frames: world frame of the calibrations (Z up); positions in `options.units`.
// --calib DIR: every camera whose name has DIR/NAME.yaml uses that calibration instead of the
// journalled one (a better calibration, same 2D data).
// Labelling: twice forwards (the second pass primed by the first), then once backwards to fill
// the forward result's gaps (backward_fill.h); every position is a triangulation of its group's
// own 2D points. Filters, each only when asked, in this order: gap filling (--max-gap), One-Euro
// (--one-euro), Butterworth (--lowpass); the journal is never changed (filters.h). Motion analysis
// (motion_analysis.h): when the marker set has bones, WriteTakeExports also writes take_motion.csv
// and take_motion_stats.csv. Threading: reentrant. Failure: an Error naming the folder or file; a
// damaged journal is not an error: LoadedTake::scan says what was read and what was dropped.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "common/formats/bvh_writer.h"
#include "common/formats/marker_take.h"
#include "common/markers/marker_set.h"
#include "common/util/status.h"
#include "server/export/filters.h"
#include "server/take/journal_format.h"

namespace mocap {

struct ExportOptions {
  LengthUnit units = LengthUnit::kMillimetre;
  std::string calib_dir;  // empty: the journal's calibrations
  // Replaces the journal's marker set (the same names in the same order: the clients' labels
  // index it), e.g. to label a take again with the set's pose. Empty: the journal's.
  std::optional<MarkerSet> marker_set;
  // Label the take twice: the second pass starts knowing what the first learnt over the whole
  // take (MarkerLabeller::PrimeFrom). false: one pass, exactly as live.
  bool two_pass = true;
  // Then label it once more from the last group to the first, and fill the forward result's
  // gaps where the backward track joins it (backward_fill.h). Off with single-pass labelling.
  bool backward_pass = true;
  // Then bridge short gaps from the groups' own 2D points (gap_bridge.h). Off with single-pass
  // labelling and with no backward pass (it needs the groups after a gap too).
  bool bridge_gaps = true;
  double lowpass_hz = 0;  // > 0: zero-phase 2nd-order Butterworth (filters.h)
  int max_gap = 0;        // > 0: fill gaps up to this many frames with a cubic spline
  std::optional<MarkerOneEuroOptions> one_euro;  // the One-Euro filter on every marker (filters.h)
  // Called now and then with the fraction of the labelling done, all passes (0..1).
  std::function<void(double)> progress;
};

struct LoadedTake {
  std::string dir;
  take::TakeInfo info;
  take::JournalScan scan;
  MarkerSet marker_set;                   // names M0, M1, ... when the take had none
  std::vector<std::string> camera_names;  // by slot
  std::vector<std::string> recalibrated;  // cameras whose calibration came from --calib
  MarkerTake take;                        // after the optional filters
  std::vector<std::vector<bool>> filled;  // [frame][marker]: filled by --max-gap
  int filled_samples = 0;
  int backward_samples = 0;   // measurements the backward pass added (ExportOptions::backward_pass)
  int backward_replaced = 0;  // forward points it replaced (seen by more cameras backwards)
  // forward points of another marker on a point it filled, seen by fewer cameras, removed
  int backward_taken_back = 0;
  std::string backward_error;  // why the backward pass added nothing (the forward result stands)
  int bridged_samples = 0;     // measurements the gap bridge added (ExportOptions::bridge_gaps)
  std::string bridge_error;    // why the gap bridge added nothing
};

StatusOr<LoadedTake> LoadTake(const std::string& take_dir, const ExportOptions& options);

// The formats, in the order the server writes them: trc, csv, c3d, bvh.
const std::vector<std::string>& ExportFormats();
// Writes `loaded.take` as `format` to `path` (atomically); `skeleton` is the BVH's.
Status WriteTakeAs(const std::string& format, const std::string& path, const LoadedTake& loaded,
                   BvhSkeleton skeleton = BvhSkeleton::kMarkers);
// Writes DIR/take.<format> for each format, then (when the marker set has bones) the motion
// analysis DIR/take_motion.csv and DIR/take_motion_stats.csv; returns the first error.
Status WriteTakeExports(const LoadedTake& loaded, const std::vector<std::string>& formats,
                        BvhSkeleton skeleton = BvhSkeleton::kMarkers);
// The motion analysis of `loaded.take` from its marker set's bones: `csv_path` per frame and
// MotionStatsPath(csv_path) for the statistics. An Error when the marker set has no bone.
Status WriteMotionAnalysis(const LoadedTake& loaded, const std::string& csv_path);
constexpr const char* kMotionCsvFileName = "take_motion.csv";
// Writes DIR/take.json: state, figures (frames, markers, rate, cameras, groups) and the scan.
Status WriteTakeState(const LoadedTake& loaded, const std::string& state);

}  // namespace mocap
