#include "common/formats/c3d_writer.h"

#include <algorithm>
#include <cstring>

#include "common/util/atomic_file.h"

namespace mocap {
namespace {

constexpr size_t kBlock = 512;
constexpr int kLabelChars = 32;
constexpr int kLabelsPerParameter = 255;
constexpr float kScale = -0.1f;  // negative: float storage

class Bytes {
 public:
  void U8(uint8_t v) { s_.push_back(static_cast<char>(v)); }
  void I8(int8_t v) { U8(static_cast<uint8_t>(v)); }
  void I16(int v) {
    const uint16_t u = static_cast<uint16_t>(v);
    U8(u & 0xff);
    U8(u >> 8);
  }
  void F32(float v) {
    uint32_t u;
    std::memcpy(&u, &v, 4);
    for (int i = 0; i < 4; ++i) U8(static_cast<uint8_t>(u >> (8 * i)));
  }
  void Text(const std::string& t) { s_ += t; }
  void PadTo(size_t n) { s_.resize(n, '\0'); }
  size_t size() const { return s_.size(); }
  std::string& str() { return s_; }
  void PatchI16(size_t at, int v) {
    const uint16_t u = static_cast<uint16_t>(v);
    s_[at] = static_cast<char>(u & 0xff);
    s_[at + 1] = static_cast<char>(u >> 8);
  }

 private:
  std::string s_;
};

// One parameter section, written group by group.
class Parameters {
 public:
  void Group(int id, const std::string& name) {
    Begin(name, static_cast<int8_t>(-id));
    out_.U8(0);  // no description
  }
  void Int16s(int group, const std::string& name, const std::vector<int>& values) {
    Begin(name, static_cast<int8_t>(group));
    out_.I8(2);
    out_.U8(1);
    out_.U8(static_cast<uint8_t>(values.size()));
    for (int v : values) out_.I16(v);
    out_.U8(0);
  }
  void Int16(int group, const std::string& name, int value) {
    Begin(name, static_cast<int8_t>(group));
    out_.I8(2);
    out_.U8(0);
    out_.I16(value);
    out_.U8(0);
  }
  void Float(int group, const std::string& name, float value) {
    Begin(name, static_cast<int8_t>(group));
    out_.I8(4);
    out_.U8(0);
    out_.F32(value);
    out_.U8(0);
  }
  // A character array of `texts`, each padded to `width` (one string when texts has one entry).
  void Chars(int group, const std::string& name, const std::vector<std::string>& texts,
             int width) {
    Begin(name, static_cast<int8_t>(group));
    out_.I8(-1);
    if (texts.size() == 1) {
      out_.U8(1);
      out_.U8(static_cast<uint8_t>(width));
    } else {
      out_.U8(2);
      out_.U8(static_cast<uint8_t>(width));
      out_.U8(static_cast<uint8_t>(texts.size()));
    }
    for (const std::string& t : texts) {
      std::string padded = t.substr(0, static_cast<size_t>(width));
      padded.resize(static_cast<size_t>(width), ' ');
      out_.Text(padded);
    }
    out_.U8(0);
  }
  // The section bytes, the last offset set to 0 and padded to whole blocks.
  std::string Finish(int* blocks) {
    Close();
    if (last_offset_at_ != 0) out_.PatchI16(last_offset_at_, 0);
    *blocks = static_cast<int>((out_.size() + kBlock - 1) / kBlock);
    out_.PadTo(static_cast<size_t>(*blocks) * kBlock);
    return out_.str();
  }
  size_t size() const { return out_.size(); }

 private:
  void Begin(const std::string& name, int8_t id) {
    Close();
    out_.I8(static_cast<int8_t>(name.size()));
    out_.I8(id);
    out_.Text(name);
    last_offset_at_ = out_.size();
    out_.I16(0);
  }
  // Sets the previous entry's offset-to-next (counted from its offset field).
  void Close() {
    if (last_offset_at_ != 0) {
      out_.PatchI16(last_offset_at_, static_cast<int>(out_.size() - last_offset_at_));
    }
  }
  Bytes out_ = [] {
    Bytes b;
    b.U8(1);
    b.U8(0x50);
    b.U8(0);   // block count, patched by the caller
    b.U8(84);  // Intel
    return b;
  }();
  size_t last_offset_at_ = 0;
};

std::string ParameterSection(const MarkerTake& take, int data_start, int* blocks) {
  const int markers = take.marker_count();
  const int frames = take.frame_count();
  const int last = take.first_frame + std::max(frames, 1) - 1;
  const float rate = static_cast<float>(take.frame_rate_hz);
  Parameters p;
  p.Group(1, "POINT");
  p.Int16(1, "USED", markers);
  p.Float(1, "SCALE", kScale);
  p.Float(1, "RATE", rate);
  p.Int16(1, "DATA_START", data_start);
  p.Int16(1, "FRAMES", std::min(frames, 65535));
  p.Chars(1, "UNITS", {take.units == LengthUnit::kMetre ? "m" : "mm"}, 2);
  for (int chunk = 0; chunk * kLabelsPerParameter < std::max(markers, 1); ++chunk) {
    const int begin = chunk * kLabelsPerParameter;
    const int end = std::min(markers, begin + kLabelsPerParameter);
    std::vector<std::string> labels(take.marker_names.begin() + begin,
                                    take.marker_names.begin() + end);
    std::vector<std::string> descriptions(labels.size(), "");
    if (labels.empty()) labels.push_back(""), descriptions.push_back("");
    const std::string suffix = chunk == 0 ? "" : std::to_string(chunk + 1);
    p.Chars(1, "LABELS" + suffix, labels, kLabelChars);
    p.Chars(1, "DESCRIPTIONS" + suffix, descriptions, kLabelChars);
  }
  p.Chars(1, "X_SCREEN", {"+X"}, 2);
  p.Chars(1, "Y_SCREEN", {"+Z"}, 2);
  p.Group(2, "ANALOG");
  p.Int16(2, "USED", 0);
  p.Float(2, "RATE", rate);
  p.Group(3, "TRIAL");
  p.Int16s(3, "ACTUAL_START_FIELD", {take.first_frame & 0xffff, take.first_frame >> 16});
  p.Int16s(3, "ACTUAL_END_FIELD", {last & 0xffff, last >> 16});
  std::string bytes = p.Finish(blocks);
  bytes[2] = static_cast<char>(*blocks);
  return bytes;
}

void Header(const MarkerTake& take, int data_start, Bytes* out) {
  const int frames = take.frame_count();
  const int last = take.first_frame + std::max(frames, 1) - 1;
  out->U8(2);
  out->U8(0x50);
  out->I16(take.marker_count());
  out->I16(0);  // analog measurements per frame
  out->I16(std::min(take.first_frame, 65535));
  out->I16(std::min(last, 65535));
  out->I16(10);  // maximum interpolation gap
  out->F32(kScale);
  out->I16(data_start);
  out->I16(0);  // analog samples per frame
  out->F32(static_cast<float>(take.frame_rate_hz));
  out->PadTo(kBlock);
}

}  // namespace

std::string C3dBytes(const MarkerTake& take, const C3dWriteOptions& options) {
  int blocks = 0;
  ParameterSection(take, 0, &blocks);  // the size does not depend on DATA_START's value
  const int data_start = 2 + blocks;
  const std::string parameters = ParameterSection(take, data_start, &blocks);
  Bytes out;
  Header(take, data_start, &out);
  out.Text(parameters);
  const float measured = 1.0f;  // residual word 1, i.e. 1 x |SCALE| once converted to an integer
  for (int f = 0; f < take.frame_count(); ++f) {
    for (int m = 0; m < take.marker_count(); ++m) {
      if (!take.IsVisible(f, m)) {
        out.F32(0), out.F32(0), out.F32(0), out.F32(-1);
        continue;
      }
      const Eigen::Vector3d& p = take.positions[f][m];
      const bool filled = f < static_cast<int>(options.interpolated.size()) &&
                          m < static_cast<int>(options.interpolated[f].size()) &&
                          options.interpolated[f][m];
      out.F32(static_cast<float>(p.x())), out.F32(static_cast<float>(p.y()));
      out.F32(static_cast<float>(p.z())), out.F32(filled ? 0.0f : measured);
    }
  }
  return std::move(out.str());
}

Status WriteC3dFile(const std::string& path, const MarkerTake& take,
                    const C3dWriteOptions& options) {
  return WriteFileAtomically(path, C3dBytes(take, options));
}

}  // namespace mocap
