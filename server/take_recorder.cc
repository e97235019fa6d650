#include "server/take_recorder.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "common/formats/csv_writer.h"
#include "common/formats/trc_writer.h"

namespace mocap {
namespace {
constexpr int64_t kMaxRows = 10'000'000;  // a day at 120 Hz: guards against a wild sequence
}

MarkerTake TakeRecorder::BuildTake(const std::vector<std::string>& marker_names,
                                   double frame_rate_hz, SyncMode mode, LengthUnit units) const {
  MarkerTake take;
  take.marker_names = marker_names;
  take.frame_rate_hz = frame_rate_hz;
  take.units = units;
  take.up_axis = UpAxis::kZ;
  if (frames_.empty() || frame_rate_hz <= 0) return take;
  const double scale = 1.0 / MetresPerUnit(units);
  const double period_ns = 1e9 / frame_rate_hz;
  const int64_t first_seq = static_cast<int64_t>(frames_.front().sequence);
  const int64_t first_t = frames_.front().t_ns;
  auto row_of = [&](const Frame3D& f) -> int64_t {
    if (mode == SyncMode::kSequence) return static_cast<int64_t>(f.sequence) - first_seq;
    return std::llround((f.t_ns - first_t) / period_ns);
  };
  int64_t rows = 0;
  for (const Frame3D& f : frames_) rows = std::max(rows, row_of(f) + 1);
  rows = std::min(rows, kMaxRows);
  take.first_frame = mode == SyncMode::kSequence ? static_cast<int>(first_seq + 1) : 1;
  const int markers = static_cast<int>(marker_names.size());
  take.positions.assign(rows, std::vector<Eigen::Vector3d>(markers, MarkerTake::Missing()));
  std::vector<bool> filled(rows, false);
  for (const Frame3D& f : frames_) {
    const int64_t row = row_of(f);
    if (row < 0 || row >= rows || filled[row]) continue;  // the first group of a row wins
    filled[row] = true;
    for (int m = 0; m < markers && m < static_cast<int>(f.markers.size()); ++m) {
      if (f.markers[m].position_m) take.positions[row][m] = *f.markers[m].position_m * scale;
    }
  }
  return take;
}

Status WriteTake(const std::string& dir, const MarkerTake& take,
                 const std::vector<std::string>& exports) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{dir + ": cannot create the folder: " + ec.message()};
  for (const std::string& format : exports) {
    const std::string path = dir + "/take." + format;
    Status written = format == "trc"   ? WriteTrcFile(path, take)
                     : format == "csv" ? WriteCsvFile(path, take)
                                       : Status(Error{"--export " + format +
                                                      ": not supported by the server yet "
                                                      "(use mocap-export)"});
    if (!written.ok()) return written;
  }
  return OkStatus();
}

}  // namespace mocap
