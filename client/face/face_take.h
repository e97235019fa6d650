// One face take: per frame, its capture time and every marker's position relative to the nose
// (x right, y up, pixels times --scale), and the files it is saved as.
//
// Files (docs/face.md): DIR/take_NNN.csv with the header `frame,time_s,<name>_x,<name>_y,...`,
// one row per frame, empty cells where a marker was lost (every cell when the nose was lost);
// with --smooth also DIR/take_NNN.smooth.csv (same columns, One-Euro smoothed);
// DIR/take_NNN.bvh (smoothed when asked): root joint = the nose (always 0 0 0), one translating
// JOINT per other marker, every frame, Frame Time = the mean period of the capture timestamps, z =
// 0. BVH cannot say "lost": a lost marker keeps its last position there (its first-frame position
// before it is first seen), so the channel count never changes. NNN is the first number from 001
// whose .bvh and .csv do not exist: a take is never overwritten.
//
// Threading: not thread-safe.
// Failure: SaveFaceTake returns an Error naming the file (folder missing, not writable, no frame).
#pragma once

#include <opencv2/core/types.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "client/face/one_euro.h"
#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

struct FaceTake {
  std::vector<std::string> marker_names;  // nose first
  std::vector<double> time_s;             // capture time of each frame, first frame at 0
  std::vector<std::vector<std::optional<cv::Point2f>>> positions;  // [frame][marker]

  int frame_count() const { return static_cast<int>(time_s.size()); }
};

// Positions relative to the nose (marker 0), x right, y up, times `scale`; all nullopt when the
// nose is lost. Input: image pixels, x right, y down.
std::vector<std::optional<cv::Point2f>> RelativeToNose(
    const std::vector<std::optional<cv::Point2f>>& image_px, double scale);

// Mean period of the timestamps (0 with fewer than 2 frames).
double MeanFramePeriod(const std::vector<double>& time_s);

void WriteFaceCsv(std::ostream& out, const FaceTake& take);
// The take as translating joints (lost markers hold their last position), Y up, for WriteBvh.
MarkerTake ToBvhTake(const FaceTake& take);

// The take with each marker's track One-Euro smoothed (the nose stays at the origin).
FaceTake SmoothFaceTake(const FaceTake& take, const OneEuroOptions& options);

// "DIR/take_NNN" (no extension): the first number whose .bvh and .csv are both free.
StatusOr<std::string> NextTakeStem(const std::string& dir);
// Writes STEM.csv and STEM.bvh in the next free number under `dir`; returns the stem. With
// `smoothed` (same frames), the CSV stays raw, STEM.smooth.csv holds the smoothed positions and
// the BVH is written from them.
StatusOr<std::string> SaveFaceTake(const std::string& dir, const FaceTake& take,
                                   const FaceTake* smoothed = nullptr);

}  // namespace mocap
