// Test helper: writes small C3D files byte by byte, for any processor type and storage, so the
// reader can be tested on layouts that the bundled takes do not cover (DEC, MIPS, cm, ...).
// Independent of the reader: it encodes from the C3D specification.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace mocap::testing {

struct C3dSpec {
  int processor = 84;  // 84 Intel, 85 DEC, 86 MIPS
  bool float_storage = false;
  double scale = 0.1;  // magnitude; the sign is set from float_storage
  float rate_hz = 100;
  int first_frame = 1;
  int used = -1;  // POINT:USED; -1: the number of markers in `points`
  std::vector<std::string> labels;
  int label_length = 8;
  std::string units = "mm";
  int analog_per_frame = 0;  // analog words per frame (written as 0)
  // [frame][marker] = x, y, z, residual (residual < 0: invalid point).
  std::vector<std::vector<std::array<double, 4>>> points;
};

class C3dBytes {
 public:
  explicit C3dBytes(int processor) : processor_(processor) {}
  std::string bytes;
  void U8(int v) { bytes.push_back(static_cast<char>(v & 0xff)); }
  void I16(int v) {
    const uint16_t u = static_cast<uint16_t>(v);
    if (processor_ == 86) {
      U8(u >> 8), U8(u);
    } else {
      U8(u), U8(u >> 8);
    }
  }
  void F32(double value) {
    float f = static_cast<float>(processor_ == 85 ? value * 4 : value);
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    if (processor_ == 86) {
      U8(bits >> 24), U8(bits >> 16), U8(bits >> 8), U8(bits);
    } else if (processor_ == 85) {  // VAX F: high 16-bit word first, each word little-endian
      U8(bits >> 16), U8(bits >> 24), U8(bits), U8(bits >> 8);
    } else {
      U8(bits), U8(bits >> 8), U8(bits >> 16), U8(bits >> 24);
    }
  }
  void Chars(const std::string& text, std::size_t length) {
    for (std::size_t i = 0; i < length; ++i) U8(i < text.size() ? text[i] : ' ');
  }
  void PadToBlock() {
    while (bytes.size() % 512 != 0) U8(0);
  }

 private:
  int processor_;
};

// A parameter record: name, group id, type, dims, and already-encoded data.
inline void AddParameter(C3dBytes* out, const std::string& name, int group, int type,
                         const std::vector<int>& dims, const std::string& data, bool last) {
  out->U8(static_cast<int>(name.size()));
  out->U8(group);
  out->Chars(name, name.size());
  const int next =
      last ? 0 : 2 + 1 + 1 + static_cast<int>(dims.size()) + static_cast<int>(data.size()) + 1;
  out->I16(next);
  out->U8(type);
  out->U8(static_cast<int>(dims.size()));
  for (int d : dims) out->U8(d);
  out->bytes += data;
  out->U8(0);  // description length
}

inline std::string BuildC3d(const C3dSpec& spec) {
  const int markers = spec.points.empty() ? 0 : static_cast<int>(spec.points[0].size());
  const int used = spec.used < 0 ? markers : spec.used;
  const int frames = static_cast<int>(spec.points.size());
  const double signed_scale = spec.float_storage ? -spec.scale : spec.scale;
  const int data_block = 3;  // header, one parameter block, data
  C3dBytes out(spec.processor);
  // Header block.
  out.U8(2), out.U8(0x50);
  out.I16(used), out.I16(spec.analog_per_frame), out.I16(spec.first_frame);
  out.I16(spec.first_frame + frames - 1), out.I16(0);
  out.F32(signed_scale);
  out.I16(data_block), out.I16(0);
  out.F32(spec.rate_hz);
  out.PadToBlock();
  // Parameter block.
  out.U8(1), out.U8(0x50), out.U8(1), out.U8(spec.processor);
  out.U8(5), out.U8(-1 & 0xff), out.Chars("POINT", 5), out.I16(3), out.U8(0);
  auto encode = [&](auto fill) {
    C3dBytes data(spec.processor);
    fill(&data);
    return data.bytes;
  };
  AddParameter(&out, "USED", 1, 2, {}, encode([&](C3dBytes* d) { d->I16(used); }), false);
  AddParameter(&out, "SCALE", 1, 4, {}, encode([&](C3dBytes* d) { d->F32(signed_scale); }), false);
  AddParameter(&out, "RATE", 1, 4, {}, encode([&](C3dBytes* d) { d->F32(spec.rate_hz); }), false);
  AddParameter(&out, "DATA_START", 1, 2, {}, encode([&](C3dBytes* d) { d->I16(data_block); }),
               false);
  AddParameter(&out, "UNITS", 1, -1, {static_cast<int>(spec.units.size())},
               encode([&](C3dBytes* d) { d->Chars(spec.units, spec.units.size()); }), false);
  AddParameter(&out, "LABELS", 1, -1, {spec.label_length, static_cast<int>(spec.labels.size())},
               encode([&](C3dBytes* d) {
                 for (const auto& l : spec.labels) d->Chars(l, spec.label_length);
               }),
               true);
  out.PadToBlock();
  // Data.
  for (const auto& frame : spec.points) {
    for (const auto& p : frame) {
      for (int k = 0; k < 4; ++k) {
        if (spec.float_storage) {
          out.F32(p[k]);
        } else {
          out.I16(k < 3 ? static_cast<int>(std::lround(p[k] / spec.scale))
                        : static_cast<int>(p[k]));
        }
      }
    }
    for (int a = 0; a < spec.analog_per_frame; ++a) {
      if (spec.float_storage) {
        out.F32(0);
      } else {
        out.I16(0);
      }
    }
  }
  out.PadToBlock();
  return out.bytes;
}

}  // namespace mocap::testing
