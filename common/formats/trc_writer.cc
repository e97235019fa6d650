#include "common/formats/trc_writer.h"

#include <filesystem>
#include <sstream>

#include "common/formats/number_format.h"
#include "common/util/atomic_file.h"

namespace mocap {

void WriteTrc(std::ostream& out, const MarkerTake& take, const std::string& file_name) {
  const int frames = take.frame_count();
  const int markers = take.marker_count();
  const std::string rate = FormatTime(take.frame_rate_hz);
  out << "PathFileType\t4\t(X/Y/Z)\t" << file_name << "\n";
  out << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
         "\tOrigNumFrames\n";
  out << rate << "\t" << rate << "\t" << frames << "\t" << markers << "\t"
      << LengthUnitName(take.units) << "\t" << rate << "\t" << take.first_frame << "\t" << frames
      << "\n";
  out << "Frame#\tTime";
  for (const std::string& name : take.marker_names) out << "\t" << name << "\t\t";
  out << "\n\t";
  for (int m = 1; m <= markers; ++m) out << "\tX" << m << "\tY" << m << "\tZ" << m;
  out << "\n\n";
  for (int f = 0; f < frames; ++f) {
    out << take.first_frame + f << "\t" << FormatTime(f / take.frame_rate_hz);
    for (int m = 0; m < markers; ++m) {
      if (!take.IsVisible(f, m)) {
        out << "\t\t\t";
        continue;
      }
      const Eigen::Vector3d& p = take.positions[f][m];
      out << "\t" << FormatCoordinate(p.x()) << "\t" << FormatCoordinate(p.y()) << "\t"
          << FormatCoordinate(p.z());
    }
    out << "\n";
  }
}

Status WriteTrcFile(const std::string& path, const MarkerTake& take) {
  std::ostringstream out;
  WriteTrc(out, take, std::filesystem::path(path).filename().string());
  return WriteFileAtomically(path, out.str());
}

}  // namespace mocap
