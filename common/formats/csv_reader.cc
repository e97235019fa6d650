#include "common/formats/csv_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "common/markers/marker_set.h"

namespace mocap {
namespace {

constexpr size_t kMaxRows = 10'000'000;

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(*value);
}

// "<name>_x_mm" -> name and unit; false when the cell does not end in _<axis>_<unit>.
bool ParseColumn(const std::string& cell, char axis, std::string* name, std::string* unit) {
  const size_t last = cell.rfind('_');
  if (last == std::string::npos || last < 2) return false;
  *unit = cell.substr(last + 1);
  const std::string head = cell.substr(0, last);
  const std::string suffix = std::string("_") + axis;
  if (head.size() <= suffix.size() || head.compare(head.size() - 2, 2, suffix) != 0) return false;
  *name = head.substr(0, head.size() - 2);
  return true;
}

}  // namespace

StatusOr<MarkerTake> ReadCsv(std::istream& in, const std::string& source) {
  std::string line;
  if (!std::getline(in, line)) return Error{source + ": empty file, expected a CSV header"};
  const std::vector<std::string> header = SplitCells(line);
  if (header.size() < 2 || header[0] != "frame" || header[1] != "time_s" ||
      (header.size() - 2) % 3 != 0) {
    return Error{source + ": line 1: expected frame,time_s then x,y,z columns per marker"};
  }
  const size_t markers = (header.size() - 2) / 3;
  if (markers > static_cast<size_t>(kMaxMarkers)) {
    return Error{source + ": more than " + std::to_string(kMaxMarkers) + " markers"};
  }
  MarkerTake take;
  for (size_t m = 0; m < markers; ++m) {
    std::string names[3], units[3];
    for (int a = 0; a < 3; ++a) {
      if (!ParseColumn(header[2 + 3 * m + a], "xyz"[a], &names[a], &units[a]) ||
          names[a] != names[0] || units[a] != units[0]) {
        return Error{source + ": line 1: column '" + header[2 + 3 * m + a] +
                     "' is not <name>_" + "xyz"[a] + "_<unit> of marker " + names[0]};
      }
    }
    const auto unit = ParseLengthUnit(units[0]);
    if (!unit) return Error{source + ": line 1: unit '" + units[0] + "': expected mm or m"};
    take.units = *unit;
    take.marker_names.push_back(names[0]);
  }
  std::vector<double> times;
  for (size_t row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    if (take.positions.size() >= kMaxRows) return Error{source + ": more than 10 million rows"};
    const std::vector<std::string> cells = SplitCells(line);
    const std::string where = source + ": line " + std::to_string(row) + ": ";
    if (cells.size() != header.size()) {
      return Error{where + std::to_string(cells.size()) + " cells, the header has " +
                   std::to_string(header.size())};
    }
    double frame = 0, t = 0;
    if (!ParseNumber(cells[0], &frame) || !ParseNumber(cells[1], &t)) {
      return Error{where + "bad frame number or time"};
    }
    if (take.positions.empty()) take.first_frame = static_cast<int>(frame);
    times.push_back(t);
    std::vector<Eigen::Vector3d> positions(markers, MarkerTake::Missing());
    for (size_t m = 0; m < markers; ++m) {
      const std::string* c = &cells[2 + 3 * m];
      if (c[0].empty() && c[1].empty() && c[2].empty()) continue;
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) {
        if (!ParseNumber(c[a], &p[a])) {
          return Error{where + "marker " + take.marker_names[m] + ": '" + c[a] +
                       "' is not a number (a missing marker is three empty cells)"};
        }
      }
      positions[m] = p;
    }
    take.positions.push_back(std::move(positions));
  }
  if (times.size() >= 2 && times[1] > times[0]) {
    const double hz = 1.0 / (times[1] - times[0]);  // times have 6 decimals: snap to whole Hz
    take.frame_rate_hz = std::abs(hz - std::round(hz)) < 0.01 ? std::round(hz) : hz;
  }
  return take;
}

StatusOr<MarkerTake> ReadCsvFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open: " + std::strerror(errno)};
  return ReadCsv(in, path);
}

}  // namespace mocap
