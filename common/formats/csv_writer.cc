#include "common/formats/csv_writer.h"

#include <sstream>

#include "common/formats/number_format.h"
#include "common/util/atomic_file.h"

namespace mocap {

void WriteCsv(std::ostream& out, const MarkerTake& take) {
  const std::string unit = LengthUnitName(take.units);
  out << "frame,time_s";
  for (const std::string& name : take.marker_names)
    for (const char* axis : {"_x_", "_y_", "_z_"}) out << "," << name << axis << unit;
  out << "\n";
  for (int f = 0; f < take.frame_count(); ++f) {
    out << take.first_frame + f << "," << FormatTime(f / take.frame_rate_hz);
    for (int m = 0; m < take.marker_count(); ++m) {
      if (!take.IsVisible(f, m)) {
        out << ",,,";
        continue;
      }
      const Eigen::Vector3d& p = take.positions[f][m];
      out << "," << FormatCoordinate(p.x()) << "," << FormatCoordinate(p.y()) << ","
          << FormatCoordinate(p.z());
    }
    out << "\n";
  }
}

Status WriteCsvFile(const std::string& path, const MarkerTake& take) {
  std::ostringstream out;
  WriteCsv(out, take);
  return WriteFileAtomically(path, out.str());
}

}  // namespace mocap
