// The motion analyzer (issue 7): from a marker set's bones, per frame, every bone's length and
// the angle at every joint where two bones meet (a marker shared by two bones; every such pair),
// and their statistics over the take (bone-length variation is a quality measure).
//
// Units: lengths in the take's units (mm or m), angles in degrees (0..180, the angle between the
// two bone vectors leaving the shared marker). Frames: the take's own (angles and lengths do not
// depend on it). A length or angle whose markers are not all seen is NaN (an empty CSV cell).
// Statistics: mean, sample standard deviation (n - 1; 0 for one sample), min, max over the seen
// frames, and the number of samples.
// CSV: per frame "frame,time_s,<A>-<B>_<unit>...,<A>-<C>-<B>_deg..." (frame and time as the take
// CSV); statistics "quantity,unit,mean,std,min,max,samples", one row per bone then per angle.
// Threading: pure functions. Failure: the file writers return an Error naming the path; files are
// written atomically.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "common/formats/marker_take.h"
#include "common/markers/marker_set.h"
#include "common/util/status.h"

namespace mocap {

// The marker set's bones as indices into `take.marker_names` (matched by name); bones with an
// end the take does not have are left out.
std::vector<Bone> BonesInTake(const MarkerSet& set, const MarkerTake& take);

// The angle at `centre` between the bones centre->a and centre->b.
struct JointAngle {
  int centre = 0;
  int a = 0;
  int b = 0;
};
// Every pair of bones sharing a marker, in bone order.
std::vector<JointAngle> FindJointAngles(const std::vector<Bone>& bones);

struct SeriesStats {
  double mean = NAN, std = NAN, min = NAN, max = NAN;  // NaN when there is no sample
  int samples = 0;
};
SeriesStats Summarize(const std::vector<double>& series);  // NaN entries are skipped

struct MotionAnalysis {
  std::vector<std::string> marker_names;
  LengthUnit units = LengthUnit::kMillimetre;
  double frame_rate_hz = 0;
  int first_frame = 1;
  std::vector<Bone> bones;                     // take marker indices
  std::vector<JointAngle> angles;              // take marker indices
  std::vector<std::vector<double>> length;     // [bone][frame], take units; NaN: missing
  std::vector<std::vector<double>> angle_deg;  // [angle][frame]; NaN: missing

  int frame_count() const { return length.empty() ? 0 : static_cast<int>(length[0].size()); }
};

// `bones` in take indices (BonesInTake).
MotionAnalysis AnalyzeMotion(const MarkerTake& take, const std::vector<Bone>& bones);

// Column names: "LFHD-RFHD" for a bone, "LFWT-LTHI-LKNE" for the angle at LTHI.
std::string BoneName(const MotionAnalysis& analysis, int bone);
std::string AngleName(const MotionAnalysis& analysis, int angle);

void WriteMotionCsv(std::ostream& out, const MotionAnalysis& analysis);
void WriteMotionStatsCsv(std::ostream& out, const MotionAnalysis& analysis);
// "dir/F.csv" -> "dir/F_stats.csv" (appends "_stats" when there is no ".csv").
std::string MotionStatsPath(const std::string& csv_path);
// Writes `csv_path` (per frame) and MotionStatsPath(csv_path) (statistics).
Status WriteMotionCsvFiles(const std::string& csv_path, const MotionAnalysis& analysis);

}  // namespace mocap
