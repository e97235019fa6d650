#include "common/formats/trc_reader.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <string_view>
#include <vector>

#include "common/markers/marker_set.h"

namespace mocap {
namespace {

std::string Trim(std::string_view text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  return std::string(text.substr(begin, end - begin));
}

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t begin = 0;
  while (true) {
    const std::size_t tab = line.find('\t', begin);
    cells.push_back(Trim(std::string_view(line).substr(begin, tab - begin)));
    if (tab == std::string::npos) break;
    begin = tab + 1;
  }
  return cells;
}

std::vector<std::string> NonEmpty(const std::vector<std::string>& cells) {
  std::vector<std::string> out;
  for (const std::string& cell : cells) {
    if (!cell.empty()) out.push_back(cell);
  }
  return out;
}

// Reads lines of bounded length, counting them (1-based) for error messages. A line grows as it
// is read: no buffer of the largest allowed line per file (with a 1 MiB one the fuzz target ran
// about 100 inputs a second).
class LineReader {
 public:
  LineReader(std::istream& in, const std::string& source) : in_(in), source_(source) {}
  // False at the end of the stream; sets `error` when a line is too long.
  bool Next(std::string* line, std::string* error) {
    line->clear();
    std::streambuf* buffer = in_.rdbuf();
    if (buffer == nullptr) return false;
    bool any = false;
    for (int c = buffer->sbumpc(); c != std::char_traits<char>::eof(); c = buffer->sbumpc()) {
      any = true;
      if (c == '\n') break;
      if (line->size() >= kMaxTrcLineBytes) {
        *error = Where() + "line longer than " + std::to_string(kMaxTrcLineBytes) + " bytes";
        return false;
      }
      line->push_back(static_cast<char>(c));
    }
    if (!any) return false;
    ++line_number_;
    if (!line->empty() && line->back() == '\r') line->pop_back();
    return true;
  }
  std::string Where() const {
    return source_ + ": line " + std::to_string(line_number_ + 1) + ": ";
  }
  std::string WhereLast() const {
    return source_ + ": line " + std::to_string(line_number_) + ": ";
  }

 private:
  std::istream& in_;
  const std::string& source_;
  int line_number_ = 0;
};

// Header keys (line 2) and values (line 3). Some writers pad values with extra tabs, so when
// the cell counts differ the non-empty values are matched to the keys.
StatusOr<std::map<std::string, std::string>> HeaderFields(const std::string& keys_line,
                                                          const std::string& values_line,
                                                          const std::string& where) {
  const std::vector<std::string> keys = NonEmpty(SplitTabs(keys_line));
  std::vector<std::string> values = SplitTabs(values_line);
  if (values.size() != keys.size()) values = NonEmpty(values);
  if (values.size() != keys.size()) {
    return Error{where + std::to_string(values.size()) + " header values for " +
                 std::to_string(keys.size()) + " header keys"};
  }
  std::map<std::string, std::string> fields;
  for (std::size_t i = 0; i < keys.size(); ++i) fields[keys[i]] = values[i];
  return fields;
}

// Parses a whole cell as a number; nullopt if it is not one.
std::optional<double> ParseNumber(const std::string& cell) {
  if (cell.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size() || errno == ERANGE) return std::nullopt;
  return value;
}

struct TrcHeader {
  double rate_hz = 0;
  LengthUnit units = LengthUnit::kMillimetre;
  std::vector<std::string> names;
};

StatusOr<TrcHeader> ReadHeader(LineReader* lines, const std::string& source) {
  std::string line[5], error;
  for (int i = 0; i < 5; ++i) {
    if (!lines->Next(&line[i], &error)) {
      return Error{error.empty() ? source + ": TRC header ends at line " + std::to_string(i + 1)
                                 : error};
    }
  }
  if (line[0].rfind("PathFileType", 0) != 0) {
    return Error{source + ": line 1: not a TRC file (expected 'PathFileType')"};
  }
  auto fields = HeaderFields(line[1], line[2], source + ": line 3: ");
  if (!fields.ok()) return Error{fields.error()};
  TrcHeader header;
  const auto rate = ParseNumber((*fields)["DataRate"]);
  if (!rate || !(*rate > 0) || !std::isfinite(*rate)) {
    return Error{source + ": line 3: DataRate '" + (*fields)["DataRate"] +
                 "' is not a positive rate"};
  }
  header.rate_hz = *rate;
  const auto units = ParseLengthUnit((*fields)["Units"]);
  if (!units) return Error{source + ": line 3: Units '" + (*fields)["Units"] + "' is not mm or m"};
  header.units = *units;

  const std::vector<std::string> cells = SplitTabs(line[3]);
  for (std::size_t i = 2; i < cells.size(); ++i) {
    if (!cells[i].empty()) header.names.push_back(StripSubjectPrefix(cells[i]));
  }
  if (header.names.size() > static_cast<std::size_t>(kMaxMarkers)) {
    return Error{source + ": line 4: " + std::to_string(header.names.size()) +
                 " markers, more than the limit of " + std::to_string(kMaxMarkers)};
  }
  const auto declared = ParseNumber((*fields)["NumMarkers"]);
  if (declared && *declared != static_cast<double>(header.names.size())) {
    return Error{source + ": line 4: " + std::to_string(header.names.size()) +
                 " marker names, but NumMarkers says " + (*fields)["NumMarkers"]};
  }
  return header;
}

// One data row into `positions`; returns the row's Frame# or an error text.
StatusOr<int> ParseRow(const std::string& line, int marker_count, const std::string& where,
                       std::vector<Eigen::Vector3d>* positions) {
  const std::vector<std::string> cells = SplitTabs(line);
  const auto frame_number = ParseNumber(cells[0]);
  if (!frame_number || *frame_number != std::floor(*frame_number) ||
      std::abs(*frame_number) > 1e9) {
    return Error{where + "Frame# '" + cells[0] + "' is not an integer"};
  }
  const std::size_t expected = 2 + 3 * static_cast<std::size_t>(marker_count);
  for (std::size_t i = expected; i < cells.size(); ++i) {
    if (!cells[i].empty()) {
      return Error{where + std::to_string(cells.size()) + " cells, more than the " +
                   std::to_string(expected) + " of Frame#, Time and the markers"};
    }
  }
  positions->assign(marker_count, MarkerTake::Missing());
  for (int m = 0; m < marker_count; ++m) {
    Eigen::Vector3d p;
    bool present = true;
    for (int axis = 0; axis < 3; ++axis) {
      const std::size_t column = 2 + 3 * m + axis;
      const std::string& cell = column < cells.size() ? cells[column] : std::string();
      const auto value = ParseNumber(cell);
      if (!value && !cell.empty() && cell != "NaN" && cell != "nan") {
        return Error{where + "column " + std::to_string(column + 1) + ": '" + cell +
                     "' is not a number"};
      }
      present = present && value && std::isfinite(*value);
      if (value) p[axis] = *value;
    }
    if (present) (*positions)[m] = p;
  }
  return static_cast<int>(*frame_number);
}

}  // namespace

StatusOr<MarkerTake> ReadTrc(std::istream& in, const std::string& source) {
  LineReader lines(in, source);
  auto header = ReadHeader(&lines, source);
  if (!header.ok()) return Error{header.error()};
  MarkerTake take;
  take.marker_names = header->names;
  take.frame_rate_hz = header->rate_hz;
  take.units = header->units;
  take.up_axis = UpAxis::kY;
  std::string line, error;
  while (lines.Next(&line, &error)) {
    if (Trim(line).empty()) continue;
    if (take.frame_count() >= kMaxTrcFrames) {
      return Error{lines.WhereLast() + "more than " + std::to_string(kMaxTrcFrames) + " rows"};
    }
    std::vector<Eigen::Vector3d> row;
    auto frame_number = ParseRow(line, take.marker_count(), lines.WhereLast(), &row);
    if (!frame_number.ok()) return Error{frame_number.error()};
    if (take.positions.empty()) take.first_frame = *frame_number;
    take.positions.push_back(std::move(row));
  }
  if (!error.empty()) return Error{error};
  if (in.bad()) return Error{source + ": read error"};
  return take;
}

StatusOr<MarkerTake> ReadTrcFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open: " + std::strerror(errno)};
  return ReadTrc(in, path);
}

}  // namespace mocap
