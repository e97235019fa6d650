// Evaluation of a reconstructed take against the ground truth it was rendered from (the
// synthetic studio). Everything is computed in world metres and reported in millimetres.
//
// Lost markers are counted exactly: the evaluation replays the synthetic cameras' observation
// model (common/synth/synthetic_view.h) with the same seeds, so it knows which markers each
// camera drew in each frame; a marker drawn by >= 2 cameras but absent from the result is lost.
// Lost samples are also counted among those where >= 2 cameras drew the marker apart: the
// evaluation renders each camera's discs as the synthetic camera does and the marker's disc is a
// connected blob (grey > foreground_level, 8-connected) holding no other marker's centre. Where
// all cameras but one merge it with a neighbour into one blob, no 2D tracker can see it on its
// own; such a sample is lost in the first count only.
// Invented samples: present in the result where fewer than 2 cameras drew the marker; not
// counted (listed with the marker they overlap) where the recorded truth has another marker
// that >= 2 cameras drew within one marker diameter of it (see the swaps below), nor where a
// camera that did not draw it drew another marker within coincident_px of where it would be,
// making 2 cameras whose image shows it (InventedSample::coincident). The same coincidence
// makes a lost sample seen apart ambiguous (LostSample::ambiguous), counted lost all the same.
// The ideal baseline triangulates those same drawn (noisy) centres directly with the N-view DLT:
// what a perfect 2D tracker would give on this rig with this noise and dropout.
//
// Identity swaps: a result sample is mislabelled when another true marker is closer to it than
// its own and it is farther than one marker radius from its own (a sample on its own marker is
// that marker, even where the recorded truth has another marker within a radius of it, as
// CMU 07_01's LTOE glitching to 10 mm of LMT5: physically impossible for solid markers), nor
// when that other true marker is within one marker diameter of its own (the recorded truth has
// two solid markers overlapping: the same glitch, where the two are one blob in every camera and
// which is which cannot be seen), nor when it is within one marker diameter of its own truth
// and fewer than 2 cameras drew its marker apart (every view of it is a blob it shares: a
// biased measurement, counted in the RMS, not another marker's blobs; CMU 07_01 frame 31, LMT5
// 16 mm off between its truth and the glitching LTOE's, 25.6 mm apart, merged in every camera);
// a swap is the onset of a run of mislabelled samples of one marker. The strict count (nearest
// truth only, whatever the distance) is reported beside it.
#pragma once

#include <string>
#include <vector>

#include "common/camera/camera_io.h"
#include "common/formats/marker_take.h"
#include "common/synth/synthetic_view.h"

namespace mocap::studio {

struct EvaluationOptions {
  SyntheticViewOptions view;  // marker size, noise, dropout as rendered (seed unused)
  uint64_t seed_base = 1;     // camera k of the rig (sorted by name) rendered with seed_base + k
  // Foreground above this grey level: the client's automatic threshold on a noise-free render
  // (client/tracking/threshold.h: background 0 + the minimum margin 8).
  int foreground_level = 8;
  // Where another marker is drawn this close (px) to where a marker would be, the camera's image
  // is the same whether the marker is there or hidden by dropout: the blob is where both are,
  // within 2.5 times the default noise (see LostSample::ambiguous, InventedSample::coincident).
  double coincident_px = 0.5;
};

struct MarkerError {
  std::string name;
  double rms_mm = 0;
  int samples = 0;
  int lost = 0;
  int lost_apart = 0;  // lost where >= 2 cameras drew it apart from every other marker
};

// A marker the cameras drew (>= 2 of them) but the result does not have in that frame.
struct LostSample {
  int frame = 0;                   // truth frame index (0-based)
  int marker = 0;                  // truth marker index
  std::vector<int> cameras_drawn;  // rig indices
  std::vector<int> cameras_apart;  // of those, where its disc was a blob of its own
  // Fewer than 2 of cameras_apart remain where no marker hidden by dropout would be within
  // coincident_px of its drawn centre: in the others the blob is the hidden one's as much as
  // its own, and which it is cannot be seen. Still counted lost (Evaluation::lost_apart).
  bool ambiguous = false;
};

// A marker the result has in a frame where fewer than 2 cameras drew it: a point no
// triangulation of that marker's own blobs could give (another marker's blobs, or invented).
struct InventedSample {
  int frame = 0;                   // truth frame index (0-based)
  int marker = 0;                  // truth marker index
  std::vector<int> cameras_drawn;  // rig indices (0 or 1 of them)
  double error_mm = 0;             // from the truth, when the truth has the marker; else -1
  // A marker >= 2 cameras drew whose truth is within one marker diameter of this one's (two
  // solid markers cannot be: the recorded truth is wrong there, as for swaps), or -1. Such a
  // sample is on that marker's blobs, and which of the two it is cannot be judged: it is listed
  // but not counted as invented.
  int overlapping = -1;
  // Not overlapping, but with the cameras where another marker is drawn within coincident_px of
  // its projection (it is hidden there by dropout), >= 2 cameras show a blob where it is: the
  // images are those of the marker seen by 2 cameras, and the sample is no invention (the truth
  // is within a few noise-widths of it). Listed, not counted as invented.
  bool coincident = false;
};

struct Evaluation {
  int truth_frames = 0;
  int result_frames_matched = 0;  // truth frames with a row in the result
  int markers = 0;                // markers of the truth found by name in the result
  int samples = 0;                // (frame, marker) pairs compared
  double rms_mm = 0;
  double max_mm = 0;
  int observable = 0;        // (frame, marker) pairs drawn by >= 2 cameras
  int lost = 0;              // observable but absent from the result
  int observable_apart = 0;  // (frame, marker) pairs drawn apart from the others by >= 2 cameras
  int lost_apart = 0;        // of those, absent from the result
  int lost_apart_ambiguous = 0;  // of those, LostSample::ambiguous
  int invented = 0;              // present in the result but drawn by < 2 cameras
  int invented_overlapping = 0;  // such samples with InventedSample::overlapping: not counted
  int invented_coincident = 0;   // such samples with InventedSample::coincident: not counted
  int identity_swaps = 0;
  int mislabelled_samples = 0;
  // Samples nearer another marker's truth beyond a radius of their own, but within a diameter
  // of it, of a marker no 2 cameras drew apart in that frame: not counted as mislabelled.
  int nearer_another_on_shared_blobs = 0;
  int nearest_truth_swaps = 0;  // the strict count: onsets of runs nearer another true marker
  double ideal_rms_mm = 0;      // ideal DLT of the drawn centres
  double ideal_max_mm = 0;
  std::vector<std::string> missing_names;  // truth markers absent from the result
  std::vector<MarkerError> per_marker;
  std::vector<LostSample> lost_samples;          // every lost one, by frame then marker
  std::vector<InventedSample> invented_samples;  // every invented one, by frame then marker
};

// `truth` and `result` in any units/up axis (converted with TakeToWorldMetres). The synthetic
// cameras send the truth's 0-based frame index as the frame sequence and the server numbers its
// rows sequence + 1, so truth frame index i is matched to the result's frame number i + 1
// (whatever the truth file's own first frame number, e.g. 235 for CMU 07_01).
Evaluation EvaluateTake(const MarkerTake& truth, const MarkerTake& result,
                        const std::vector<NamedCamera>& rig, const EvaluationOptions& options);

}  // namespace mocap::studio
