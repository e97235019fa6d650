#include "common/formats/c3d_reader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <vector>

#include "common/markers/marker_set.h"

namespace mocap {
namespace {

constexpr std::size_t kBlockBytes = 512;
constexpr int kMaxParameterRecords = 100000;

enum class Processor { kIntel = 84, kDec = 85, kMips = 86 };

// Bounds-checked little/big-endian access to the file's bytes. Callers check Has() first;
// an out-of-range read returns 0 rather than touching memory outside `bytes`.
class ByteView {
 public:
  ByteView(std::string_view bytes, Processor processor) : bytes_(bytes), processor_(processor) {}
  std::size_t size() const { return bytes_.size(); }
  bool Has(std::size_t offset, std::size_t count) const {
    return offset <= bytes_.size() && count <= bytes_.size() - offset;
  }
  uint8_t U8(std::size_t offset) const {
    return Has(offset, 1) ? static_cast<uint8_t>(bytes_[offset]) : 0;
  }
  int8_t I8(std::size_t offset) const { return static_cast<int8_t>(U8(offset)); }
  uint16_t U16(std::size_t offset) const {
    const uint16_t a = U8(offset), b = U8(offset + 1);
    return processor_ == Processor::kMips ? static_cast<uint16_t>(a << 8 | b)
                                          : static_cast<uint16_t>(b << 8 | a);
  }
  int16_t I16(std::size_t offset) const { return static_cast<int16_t>(U16(offset)); }
  float F32(std::size_t offset) const {
    uint8_t b[4];
    for (int i = 0; i < 4; ++i) b[i] = U8(offset + i);
    uint32_t bits = 0;
    if (processor_ == Processor::kMips) {
      bits = uint32_t{b[0]} << 24 | uint32_t{b[1]} << 16 | uint32_t{b[2]} << 8 | b[3];
    } else if (processor_ == Processor::kIntel) {
      bits = uint32_t{b[3]} << 24 | uint32_t{b[2]} << 16 | uint32_t{b[1]} << 8 | b[0];
    } else {
      // VAX F-float: two little-endian 16-bit words, most significant word first; exponent
      // bias 128 with the binary point before the hidden bit, so value = IEEE(bits) / 4.
      bits = uint32_t{b[1]} << 24 | uint32_t{b[0]} << 16 | uint32_t{b[3]} << 8 | b[2];
      if ((bits & 0x7f800000u) == 0) return 0.0f;  // exponent 0: zero (or reserved)
    }
    float value;
    std::memcpy(&value, &bits, sizeof value);
    return processor_ == Processor::kDec ? value / 4.0f : value;
  }
  std::string_view Chars(std::size_t offset, std::size_t count) const {
    return Has(offset, count) ? bytes_.substr(offset, count) : std::string_view();
  }

 private:
  std::string_view bytes_;
  Processor processor_;
};

struct Parameter {
  int type = 0;           // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;  // C3D order: first dimension varies fastest
  std::size_t data_offset = 0;
  std::size_t element_count = 1;
};

// "GROUP:NAME" (upper case) -> parameter.
using Parameters = std::map<std::string, Parameter>;

std::string Upper(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::string Trim(std::string_view text) {
  const auto is_pad = [](char c) { return c == ' ' || c == '\0' || c == '\t'; };
  std::size_t begin = 0, end = text.size();
  while (begin < end && is_pad(text[begin])) ++begin;
  while (end > begin && is_pad(text[end - 1])) --end;
  return std::string(text.substr(begin, end - begin));
}

// Reads one parameter's type, dimensions and data extent at `offset` (just after its name and
// next-record offset). Returns an error text, empty when fine.
std::string ParseParameterBody(const ByteView& view, std::size_t offset, std::size_t end,
                               Parameter* parameter) {
  if (!view.Has(offset, 2) || offset + 2 > end) return "parameter header past the section end";
  parameter->type = view.I8(offset);
  if (parameter->type != -1 && parameter->type != 1 && parameter->type != 2 &&
      parameter->type != 4) {
    return "unknown data type " + std::to_string(parameter->type);
  }
  const int dim_count = view.U8(offset + 1);
  if (dim_count > 7) return "too many dimensions (" + std::to_string(dim_count) + ")";
  if (!view.Has(offset + 2, dim_count)) return "dimensions past the end of the file";
  std::size_t count = 1;
  for (int i = 0; i < dim_count; ++i) {
    parameter->dims.push_back(view.U8(offset + 2 + i));
    count *= parameter->dims.back();
  }
  parameter->element_count = count;
  parameter->data_offset = offset + 2 + dim_count;
  const std::size_t bytes = count * static_cast<std::size_t>(std::abs(parameter->type));
  if (!view.Has(parameter->data_offset, bytes) || parameter->data_offset + bytes > end) {
    return "data past the end of the parameter section";
  }
  return "";
}

StatusOr<Parameters> ParseParameters(const ByteView& view, std::size_t start, std::size_t end,
                                     const std::string& source) {
  std::map<int, std::string> group_names;
  std::vector<std::pair<int, std::pair<std::string, Parameter>>> pending;
  std::size_t offset = start + 4;
  for (int record = 0; record < kMaxParameterRecords; ++record) {
    if (!view.Has(offset, 2) || offset + 2 > end) break;  // section ends without terminator
    const int name_length = std::abs(view.I8(offset));
    const int group_id = view.I8(offset + 1);
    if (name_length == 0 || group_id == 0) break;
    const std::size_t next_field = offset + 2 + name_length;
    if (!view.Has(next_field, 2) || next_field + 2 > end) {
      return Error{source + ": parameter record at byte " + std::to_string(offset) +
                   " runs past the parameter section"};
    }
    const std::string name = Upper(view.Chars(offset + 2, name_length));
    const int next = view.I16(next_field);
    if (group_id < 0) {
      group_names[-group_id] = name;
    } else {
      Parameter parameter;
      const std::string problem = ParseParameterBody(view, next_field + 2, end, &parameter);
      if (!problem.empty()) {
        return Error{source + ": parameter '" + name + "': " + problem};
      }
      pending.push_back({group_id, {name, std::move(parameter)}});
    }
    if (next == 0) break;
    if (next < 0) {
      return Error{source + ": parameter '" + name + "': negative offset to the next record"};
    }
    offset = next_field + static_cast<std::size_t>(next);
  }
  Parameters parameters;
  for (auto& [group_id, entry] : pending) {
    const auto group = group_names.find(group_id);
    if (group == group_names.end()) continue;  // parameter of an undeclared group: ignored
    parameters[group->second + ":" + entry.first] = std::move(entry.second);
  }
  return parameters;
}

// Element `index` of a numeric parameter as a double (int16 read as unsigned when `unsigned16`).
std::optional<double> Number(const ByteView& view, const Parameters& parameters,
                             const std::string& key, bool unsigned16 = false,
                             std::size_t index = 0) {
  const auto it = parameters.find(key);
  if (it == parameters.end() || index >= it->second.element_count) return std::nullopt;
  const Parameter& p = it->second;
  switch (p.type) {
    case 1:
      return view.U8(p.data_offset + index);
    case 2: {
      const std::size_t at = p.data_offset + 2 * index;
      return unsigned16 ? static_cast<double>(view.U16(at)) : view.I16(at);
    }
    case 4:
      return view.F32(p.data_offset + 4 * index);
    default:
      return std::nullopt;
  }
}

// A character parameter as strings: dims[0] is the length of each, the rest the count.
std::vector<std::string> Strings(const ByteView& view, const Parameters& parameters,
                                 const std::string& key) {
  const auto it = parameters.find(key);
  if (it == parameters.end() || it->second.type != -1) return {};
  const Parameter& p = it->second;
  if (p.dims.empty()) return {Trim(view.Chars(p.data_offset, p.element_count))};
  const std::size_t length = p.dims[0];
  if (length == 0) return {};
  std::vector<std::string> out;
  for (std::size_t i = 0; i < p.element_count / length; ++i) {
    out.push_back(Trim(view.Chars(p.data_offset + i * length, length)));
  }
  return out;
}

std::vector<std::string> MarkerNames(const ByteView& view, const Parameters& parameters, int used) {
  std::vector<std::string> labels = Strings(view, parameters, "POINT:LABELS");
  for (int k = 2; static_cast<int>(labels.size()) < used; ++k) {
    const std::string key = "POINT:LABELS" + std::to_string(k);
    if (parameters.count(key) == 0) break;
    const std::vector<std::string> more = Strings(view, parameters, key);
    labels.insert(labels.end(), more.begin(), more.end());
  }
  labels.resize(used);
  for (int i = 0; i < used; ++i) {
    labels[i] = StripSubjectPrefix(labels[i]);
    if (labels[i].empty()) labels[i] = "M" + std::to_string(i + 1);
  }
  return labels;
}

// Length unit of POINT:UNITS and the factor from the stored value to that unit.
StatusOr<std::pair<LengthUnit, double>> PointUnits(const ByteView& view,
                                                   const Parameters& parameters,
                                                   const std::string& source) {
  const std::vector<std::string> units = Strings(view, parameters, "POINT:UNITS");
  const std::string text = units.empty() ? "mm" : units[0];
  if (text == "mm" || text.empty()) return std::make_pair(LengthUnit::kMillimetre, 1.0);
  if (text == "cm") return std::make_pair(LengthUnit::kMillimetre, 10.0);
  if (text == "m") return std::make_pair(LengthUnit::kMetre, 1.0);
  return Error{source + ": POINT:UNITS '" + text + "' is not mm, cm or m"};
}

struct PointLayout {
  int used = 0;
  int frames = 0;
  bool is_float = false;
  double scale = 1;             // integer storage: stored value * scale = position
  std::size_t data_offset = 0;  // byte offset of the first frame
  std::size_t frame_bytes = 0;
};

StatusOr<PointLayout> ReadLayout(const ByteView& view, const Parameters& parameters,
                                 const std::string& source) {
  PointLayout layout;
  layout.used =
      static_cast<int>(Number(view, parameters, "POINT:USED", true).value_or(view.U16(2)));
  if (layout.used > kMaxMarkers) {
    return Error{source + ": POINT:USED is " + std::to_string(layout.used) +
                 ", more than the limit of " + std::to_string(kMaxMarkers) + " markers"};
  }
  const int first = view.U16(6), last = view.U16(8);
  if (last < first) {
    return Error{source + ": header says the last frame (" + std::to_string(last) +
                 ") comes before the first (" + std::to_string(first) + ")"};
  }
  layout.frames = last - first + 1;
  const double scale = Number(view, parameters, "POINT:SCALE").value_or(view.F32(12));
  if (!std::isfinite(scale) || scale == 0) {
    return Error{source + ": POINT:SCALE is " + std::to_string(scale)};
  }
  layout.is_float = scale < 0;
  layout.scale = std::abs(scale);
  const std::size_t data_block = static_cast<std::size_t>(
      Number(view, parameters, "POINT:DATA_START", true).value_or(view.U16(16)));
  if (data_block < 2) {
    return Error{source + ": data start block " + std::to_string(data_block) + " is invalid"};
  }
  layout.data_offset = (data_block - 1) * kBlockBytes;
  const std::size_t analog_per_frame = view.U16(4);
  layout.frame_bytes =
      (4 * static_cast<std::size_t>(layout.used) + analog_per_frame) * (layout.is_float ? 4 : 2);
  const std::size_t needed = layout.data_offset + layout.frames * layout.frame_bytes;
  if (needed > view.size()) {
    return Error{source + ": truncated: " + std::to_string(layout.frames) + " frames of " +
                 std::to_string(layout.frame_bytes) + " bytes from byte " +
                 std::to_string(layout.data_offset) + " need " + std::to_string(needed) +
                 " bytes, the file has " + std::to_string(view.size())};
  }
  return layout;
}

Eigen::Vector3d ReadPoint(const ByteView& view, const PointLayout& layout, std::size_t at,
                          double unit_factor) {
  double x, y, z;
  bool invalid;
  if (layout.is_float) {
    x = view.F32(at), y = view.F32(at + 4), z = view.F32(at + 8);
    const float residual = view.F32(at + 12);
    invalid = !(residual >= 0);  // negative (or NaN) residual: not seen
  } else {
    x = view.I16(at), y = view.I16(at + 2), z = view.I16(at + 4);
    invalid = view.I16(at + 6) < 0;
    x *= layout.scale, y *= layout.scale, z *= layout.scale;
  }
  if (invalid || (x == 0 && y == 0 && z == 0) || !std::isfinite(x) || !std::isfinite(y) ||
      !std::isfinite(z)) {
    return MarkerTake::Missing();
  }
  return Eigen::Vector3d(x, y, z) * unit_factor;
}

}  // namespace

StatusOr<MarkerTake> ParseC3d(std::string_view bytes, const std::string& source) {
  if (bytes.size() < kBlockBytes) {
    return Error{source + ": not a C3D file: " + std::to_string(bytes.size()) +
                 " bytes, shorter than the 512-byte header"};
  }
  if (static_cast<uint8_t>(bytes[1]) != 0x50) {
    return Error{source + ": not a C3D file: header byte 2 is not 0x50"};
  }
  const std::size_t parameter_block = static_cast<uint8_t>(bytes[0]);
  const std::size_t parameter_start = (parameter_block - 1) * kBlockBytes;
  if (parameter_block < 2 || parameter_start + 4 > bytes.size()) {
    return Error{source + ": parameter section (block " + std::to_string(parameter_block) +
                 ") is outside the file"};
  }
  const int processor_code = static_cast<uint8_t>(bytes[parameter_start + 3]);
  if (processor_code < 84 || processor_code > 86) {
    return Error{source + ": unknown processor type " + std::to_string(processor_code) +
                 " (expected 84 Intel, 85 DEC or 86 MIPS)"};
  }
  const ByteView view(bytes, static_cast<Processor>(processor_code));
  const std::size_t parameter_blocks = std::max<std::size_t>(1, view.U8(parameter_start + 2));
  const std::size_t parameter_end =
      std::min(bytes.size(), parameter_start + parameter_blocks * kBlockBytes);

  auto parameters = ParseParameters(view, parameter_start, parameter_end, source);
  if (!parameters.ok()) return Error{parameters.error()};
  auto layout = ReadLayout(view, *parameters, source);
  if (!layout.ok()) return Error{layout.error()};
  auto units = PointUnits(view, *parameters, source);
  if (!units.ok()) return Error{units.error()};

  MarkerTake take;
  take.marker_names = MarkerNames(view, *parameters, layout->used);
  take.frame_rate_hz = Number(view, *parameters, "POINT:RATE").value_or(view.F32(20));
  if (!(take.frame_rate_hz > 0) || !std::isfinite(take.frame_rate_hz)) {
    return Error{source + ": POINT:RATE is not a positive frame rate"};
  }
  take.units = units->first;
  take.up_axis = UpAxis::kZ;
  take.first_frame = view.U16(6);
  const std::size_t point_bytes = layout->is_float ? 16 : 8;
  take.positions.assign(layout->frames, std::vector<Eigen::Vector3d>(layout->used));
  for (int f = 0; f < layout->frames; ++f) {
    const std::size_t frame_at = layout->data_offset + f * layout->frame_bytes;
    for (int m = 0; m < layout->used; ++m) {
      take.positions[f][m] = ReadPoint(view, *layout, frame_at + m * point_bytes, units->second);
    }
  }
  return take;
}

StatusOr<MarkerTake> ReadC3d(std::istream& in, const std::string& source) {
  std::string bytes;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
    bytes.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > kMaxC3dBytes) {
      return Error{source + ": larger than the limit of " + std::to_string(kMaxC3dBytes) +
                   " bytes"};
    }
  }
  if (in.bad()) return Error{source + ": read error"};
  return ParseC3d(bytes, source);
}

StatusOr<MarkerTake> ReadC3dFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open: " + std::strerror(errno)};
  return ReadC3d(in, path);
}

}  // namespace mocap
