#include "common/formats/motion_analysis.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/formats/number_format.h"
#include "common/util/atomic_file.h"

namespace mocap {
namespace {

// The other end of `bone` when it has `marker` at one end, else -1.
int OtherEnd(const Bone& bone, int marker) {
  if (bone.from == marker) return bone.to;
  if (bone.to == marker) return bone.from;
  return -1;
}

double AngleDeg(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  return std::atan2(u.cross(v).norm(), u.dot(v)) * 180.0 / M_PI;
}

std::string Cell(double value) { return std::isfinite(value) ? FormatCoordinate(value) : ""; }

void WriteStatsRow(std::ostream& out, const std::string& name, const char* unit,
                   const std::vector<double>& series) {
  const SeriesStats s = Summarize(series);
  out << name << "," << unit << "," << Cell(s.mean) << "," << Cell(s.std) << "," << Cell(s.min)
      << "," << Cell(s.max) << "," << s.samples << "\n";
}

}  // namespace

std::vector<Bone> BonesInTake(const MarkerSet& set, const MarkerTake& take) {
  auto index = [&](int set_marker) {
    const auto it = std::find(take.marker_names.begin(), take.marker_names.end(),
                              set.names[static_cast<size_t>(set_marker)]);
    return it == take.marker_names.end() ? -1 : static_cast<int>(it - take.marker_names.begin());
  };
  std::vector<Bone> bones;
  for (const Bone& bone : set.bones) {
    if (bone.from < 0 || bone.from >= set.size() || bone.to < 0 || bone.to >= set.size()) continue;
    const Bone in_take{index(bone.from), index(bone.to)};
    if (in_take.from >= 0 && in_take.to >= 0 && in_take.from != in_take.to) {
      bones.push_back(in_take);
    }
  }
  return bones;
}

std::vector<JointAngle> FindJointAngles(const std::vector<Bone>& bones) {
  std::vector<JointAngle> angles;
  for (size_t i = 0; i < bones.size(); ++i) {
    for (size_t j = i + 1; j < bones.size(); ++j) {
      for (int centre : {bones[i].from, bones[i].to}) {
        const int a = OtherEnd(bones[i], centre), b = OtherEnd(bones[j], centre);
        if (b >= 0 && a != b) angles.push_back({centre, a, b});
      }
    }
  }
  return angles;
}

SeriesStats Summarize(const std::vector<double>& series) {
  SeriesStats s;
  double sum = 0;
  for (double v : series) {
    if (!std::isfinite(v)) continue;
    s.min = s.samples == 0 ? v : std::min(s.min, v);
    s.max = s.samples == 0 ? v : std::max(s.max, v);
    sum += v;
    ++s.samples;
  }
  if (s.samples == 0) return s;
  s.mean = sum / s.samples;
  double squares = 0;
  for (double v : series) {
    if (std::isfinite(v)) squares += (v - s.mean) * (v - s.mean);
  }
  s.std = s.samples > 1 ? std::sqrt(squares / (s.samples - 1)) : 0.0;
  return s;
}

MotionAnalysis AnalyzeMotion(const MarkerTake& take, const std::vector<Bone>& bones) {
  MotionAnalysis analysis;
  analysis.marker_names = take.marker_names;
  analysis.units = take.units;
  analysis.frame_rate_hz = take.frame_rate_hz;
  analysis.first_frame = take.first_frame;
  analysis.bones = bones;
  analysis.angles = FindJointAngles(bones);
  const int frames = take.frame_count();
  auto seen = [&](int f, int m) {
    return m >= 0 && m < take.marker_count() && take.IsVisible(f, m);
  };
  for (const Bone& bone : bones) {
    std::vector<double> length(frames, NAN);
    for (int f = 0; f < frames; ++f) {
      if (seen(f, bone.from) && seen(f, bone.to)) {
        length[f] = (take.positions[f][bone.to] - take.positions[f][bone.from]).norm();
      }
    }
    analysis.length.push_back(std::move(length));
  }
  for (const JointAngle& angle : analysis.angles) {
    std::vector<double> degrees(frames, NAN);
    for (int f = 0; f < frames; ++f) {
      if (!seen(f, angle.centre) || !seen(f, angle.a) || !seen(f, angle.b)) continue;
      const Eigen::Vector3d& c = take.positions[f][angle.centre];
      degrees[f] = AngleDeg(take.positions[f][angle.a] - c, take.positions[f][angle.b] - c);
    }
    analysis.angle_deg.push_back(std::move(degrees));
  }
  return analysis;
}

std::string BoneName(const MotionAnalysis& analysis, int bone) {
  const Bone& b = analysis.bones[static_cast<size_t>(bone)];
  return analysis.marker_names[b.from] + "-" + analysis.marker_names[b.to];
}

std::string AngleName(const MotionAnalysis& analysis, int angle) {
  const JointAngle& j = analysis.angles[static_cast<size_t>(angle)];
  return analysis.marker_names[j.a] + "-" + analysis.marker_names[j.centre] + "-" +
         analysis.marker_names[j.b];
}

void WriteMotionCsv(std::ostream& out, const MotionAnalysis& analysis) {
  const std::string unit = LengthUnitName(analysis.units);
  out << "frame,time_s";
  for (size_t b = 0; b < analysis.bones.size(); ++b) {
    out << "," << BoneName(analysis, static_cast<int>(b)) << "_" << unit;
  }
  for (size_t a = 0; a < analysis.angles.size(); ++a) {
    out << "," << AngleName(analysis, static_cast<int>(a)) << "_deg";
  }
  out << "\n";
  const double rate = analysis.frame_rate_hz > 0 ? analysis.frame_rate_hz : 1;
  for (int f = 0; f < analysis.frame_count(); ++f) {
    out << analysis.first_frame + f << "," << FormatTime(f / rate);
    for (const auto& length : analysis.length) out << "," << Cell(length[f]);
    for (const auto& degrees : analysis.angle_deg) out << "," << Cell(degrees[f]);
    out << "\n";
  }
}

void WriteMotionStatsCsv(std::ostream& out, const MotionAnalysis& analysis) {
  const char* unit = LengthUnitName(analysis.units);
  out << "quantity,unit,mean,std,min,max,samples\n";
  for (size_t b = 0; b < analysis.bones.size(); ++b) {
    WriteStatsRow(out, BoneName(analysis, static_cast<int>(b)), unit, analysis.length[b]);
  }
  for (size_t a = 0; a < analysis.angles.size(); ++a) {
    WriteStatsRow(out, AngleName(analysis, static_cast<int>(a)), "deg", analysis.angle_deg[a]);
  }
}

std::string MotionStatsPath(const std::string& csv_path) {
  const std::string ext = ".csv";
  if (csv_path.size() >= ext.size() &&
      csv_path.compare(csv_path.size() - ext.size(), ext.size(), ext) == 0) {
    return csv_path.substr(0, csv_path.size() - ext.size()) + "_stats" + ext;
  }
  return csv_path + "_stats";
}

Status WriteMotionCsvFiles(const std::string& csv_path, const MotionAnalysis& analysis) {
  std::ostringstream frames, stats;
  WriteMotionCsv(frames, analysis);
  WriteMotionStatsCsv(stats, analysis);
  if (Status s = WriteFileAtomically(csv_path, frames.str()); !s.ok()) return s;
  return WriteFileAtomically(MotionStatsPath(csv_path), stats.str());
}

}  // namespace mocap
