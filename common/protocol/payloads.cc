#include "common/protocol/payloads.h"

#include <cmath>
#include <sstream>

#include "common/camera/camera_io.h"
#include "common/protocol/codec.h"

namespace mocap::protocol::payloads {
namespace {

bool Fail(std::string* error, const std::string& reason) {
  if (error) *error = reason;
  return false;
}

bool CheckString(const std::string& s, size_t limit, const char* what, std::string* error) {
  if (s.size() <= limit) return true;
  std::ostringstream oss;
  oss << what << " is " << s.size() << " bytes, the limit is " << limit;
  return Fail(error, oss.str());
}

// Reads a string; on failure says which field and why.
bool GetString(ByteReader& r, std::string* s, size_t limit, const char* what, std::string* error) {
  if (r.GetString(s, limit)) return true;
  std::ostringstream oss;
  oss << what << ": truncated or longer than the limit of " << limit << " bytes";
  return Fail(error, oss.str());
}

bool Truncated(const char* what, std::string* error) {
  return Fail(error, std::string(what) + ": payload truncated");
}

}  // namespace

// Hello: string client_name, u32 camera_id, u16 protocol_version, string access_token.
bool Encode(const Hello& m, ByteWriter& w, std::string* error) {
  if (!CheckString(m.client_name, kMaxNameBytes, "Hello client name", error) ||
      !CheckString(m.access_token, kMaxTokenBytes, "Hello access token", error)) {
    return false;
  }
  w.PutString(m.client_name);
  w.Put(m.camera_id);
  w.Put(m.protocol_version);
  w.PutString(m.access_token);
  return true;
}
bool Decode(ByteReader& r, Hello* m, std::string* error) {
  if (!GetString(r, &m->client_name, kMaxNameBytes, "Hello client name", error)) return false;
  if (!r.Get(&m->camera_id) || !r.Get(&m->protocol_version)) return Truncated("Hello", error);
  return GetString(r, &m->access_token, kMaxTokenBytes, "Hello access token", error);
}

// Calibration: i32 width, i32 height, f64 fx fy cx cy skew, f64 k1 k2 p1 p2 k3,
// f64 rotation[9] (row-major, world to camera), f64 translation[3], u8 units (0 m, 1 mm),
// u8 has_rms, f64 rms_px.
bool Encode(const Calibration& m, ByteWriter& w, std::string*) {
  const Camera& c = m.camera;
  w.Put(static_cast<int32_t>(c.image_width));
  w.Put(static_cast<int32_t>(c.image_height));
  const Intrinsics& k = c.intrinsics;
  for (double v : {k.fx, k.fy, k.cx, k.cy, k.skew}) w.Put(v);
  const Distortion& d = c.distortion;
  for (double v : {d.k1, d.k2, d.p1, d.p2, d.k3}) w.Put(v);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) w.Put(c.rotation_cam_from_world(i, j));
  for (int i = 0; i < 3; ++i) w.Put(c.translation_cam_from_world(i));
  w.Put(static_cast<uint8_t>(c.units == LengthUnit::kMillimetre ? 1 : 0));
  w.Put(static_cast<uint8_t>(c.rms_px ? 1 : 0));
  w.Put(c.rms_px.value_or(0.0));
  return true;
}
bool Decode(ByteReader& r, Calibration* m, std::string* error) {
  Camera& c = m->camera;
  int32_t width = 0, height = 0;
  r.Get(&width);
  r.Get(&height);
  Intrinsics& k = c.intrinsics;
  for (double* v : {&k.fx, &k.fy, &k.cx, &k.cy, &k.skew}) r.Get(v);
  Distortion& d = c.distortion;
  for (double* v : {&d.k1, &d.k2, &d.p1, &d.p2, &d.k3}) r.Get(v);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.Get(&c.rotation_cam_from_world(i, j));
  for (int i = 0; i < 3; ++i) r.Get(&c.translation_cam_from_world(i));
  uint8_t units = 0, has_rms = 0;
  double rms = 0;
  r.Get(&units);
  r.Get(&has_rms);
  r.Get(&rms);
  if (!r.ok()) return Truncated("Calibration", error);
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide) {
    std::ostringstream oss;
    oss << "Calibration: image size " << width << "x" << height << " outside 1.." << kMaxImageSide;
    return Fail(error, oss.str());
  }
  if (units > 1 || has_rms > 1) return Fail(error, "Calibration: bad units or rms flag byte");
  c.image_width = width;
  c.image_height = height;
  c.units = units == 1 ? LengthUnit::kMillimetre : LengthUnit::kMetre;
  if (has_rms) c.rms_px = rms;
  const Status valid = ValidateCamera(c, "Calibration");
  if (!valid.ok()) return Fail(error, valid.error());
  return true;
}

// MarkerSet: u16 name count, strings; u16 bone count, bones as name pairs; string reference
// name (empty: none).
bool Encode(const MarkerSetMessage& m, ByteWriter& w, std::string* error) {
  const MarkerSet& s = m.marker_set;
  const Status valid = ValidateMarkerSet(s, "MarkerSet");
  if (!valid.ok()) return Fail(error, valid.error());
  if (s.names.size() > kMaxMarkerNames || s.bones.size() > kMaxBones) {
    return Fail(error, "MarkerSet: too many markers or bones");
  }
  w.Put(static_cast<uint16_t>(s.names.size()));
  for (const std::string& name : s.names) w.PutString(name);
  w.Put(static_cast<uint16_t>(s.bones.size()));
  for (const Bone& b : s.bones) {
    w.PutString(s.names[b.from]);
    w.PutString(s.names[b.to]);
  }
  w.PutString(s.reference ? s.names[*s.reference] : std::string());
  return true;
}
bool Decode(ByteReader& r, MarkerSetMessage* m, std::string* error) {
  MarkerSet& s = m->marker_set;
  uint16_t count = 0;
  if (!r.Get(&count)) return Truncated("MarkerSet", error);
  // Each name takes at least its 2-byte length: a count the payload cannot hold is a lie.
  if (count > kMaxMarkerNames || size_t{count} * 2 > r.remaining()) {
    std::ostringstream oss;
    oss << "MarkerSet: " << count << " names (limit " << kMaxMarkerNames << ") in "
        << r.remaining() << " bytes";
    return Fail(error, oss.str());
  }
  s.names.resize(count);
  for (std::string& name : s.names) {
    if (!GetString(r, &name, kMaxNameBytes, "MarkerSet name", error)) return false;
  }
  uint16_t bones = 0;
  if (!r.Get(&bones)) return Truncated("MarkerSet", error);
  if (bones > kMaxBones || size_t{bones} * 4 > r.remaining()) {
    std::ostringstream oss;
    oss << "MarkerSet: " << bones << " bones (limit " << kMaxBones << ") in " << r.remaining()
        << " bytes";
    return Fail(error, oss.str());
  }
  s.bones.reserve(bones);
  for (int i = 0; i < bones; ++i) {
    std::string from, to;
    if (!GetString(r, &from, kMaxNameBytes, "MarkerSet bone", error) ||
        !GetString(r, &to, kMaxNameBytes, "MarkerSet bone", error)) {
      return false;
    }
    const int a = s.IndexOf(from), b = s.IndexOf(to);
    if (a < 0 || b < 0) return Fail(error, "MarkerSet: bone " + from + "-" + to + " names an unknown marker");
    s.bones.push_back({a, b});
  }
  std::string reference;
  if (!GetString(r, &reference, kMaxNameBytes, "MarkerSet reference", error)) return false;
  if (!reference.empty()) {
    const int index = s.IndexOf(reference);
    if (index < 0) return Fail(error, "MarkerSet: reference " + reference + " is not a marker");
    s.reference = index;
  }
  const Status valid = ValidateMarkerSet(s, "MarkerSet");
  if (!valid.ok()) return Fail(error, valid.error());
  return true;
}

// Frame2D: u32 camera_id, u64 sequence, i64 capture_t_ns, u32 point count, then per point
// i32 marker_index (-1 unlabeled, -2 merged), f64 x_px, f64 y_px, f32 area_px.
bool Encode(const Frame2D& m, ByteWriter& w, std::string* error) {
  if (m.points.size() > kMaxPointsPerFrame) {
    return Fail(error, "Frame2D: " + std::to_string(m.points.size()) + " points, the limit is " +
                           std::to_string(kMaxPointsPerFrame));
  }
  w.Put(m.camera_id);
  w.Put(m.sequence);
  w.Put(m.capture_t_ns);
  w.Put(static_cast<uint32_t>(m.points.size()));
  for (const Point2D& p : m.points) {
    w.Put(p.marker_index);
    w.Put(p.x);
    w.Put(p.y);
    w.Put(p.area_px);
  }
  return true;
}
bool Decode(ByteReader& r, Frame2D* m, std::string* error) {
  uint32_t count = 0;
  if (!r.Get(&m->camera_id) || !r.Get(&m->sequence) || !r.Get(&m->capture_t_ns) ||
      !r.Get(&count)) {
    return Truncated("Frame2D", error);
  }
  if (count > kMaxPointsPerFrame || size_t{count} * kPointBytes != r.remaining()) {
    std::ostringstream oss;
    oss << "Frame2D: " << count << " points (limit " << kMaxPointsPerFrame << ") need "
        << size_t{count} * kPointBytes << " bytes, the payload has " << r.remaining();
    return Fail(error, oss.str());
  }
  m->points.resize(count);
  for (Point2D& p : m->points) {
    r.Get(&p.marker_index);
    r.Get(&p.x);
    r.Get(&p.y);
    r.Get(&p.area_px);
    if (p.marker_index < kMerged || p.marker_index >= static_cast<int32_t>(kMaxMarkerNames)) {
      return Fail(error, "Frame2D: marker index " + std::to_string(p.marker_index) +
                             " outside -2.." + std::to_string(kMaxMarkerNames - 1));
    }
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.area_px)) {
      return Fail(error, "Frame2D: a point has a non-finite coordinate or area");
    }
  }
  return true;
}

bool Encode(const EndOfStream& m, ByteWriter& w, std::string*) {
  w.Put(m.frames_sent);
  return true;
}
bool Decode(ByteReader& r, EndOfStream* m, std::string* error) {
  return r.Get(&m->frames_sent) || Truncated("EndOfStream", error);
}

// TimeSyncRequest: i64 client_send_t_ns, i64 offset_estimate_ns, i64 round_trip_estimate_ns.
bool Encode(const TimeSyncRequest& m, ByteWriter& w, std::string*) {
  w.Put(m.client_send_t_ns);
  w.Put(m.offset_estimate_ns);
  w.Put(m.round_trip_estimate_ns);
  return true;
}
bool Decode(ByteReader& r, TimeSyncRequest* m, std::string* error) {
  return (r.Get(&m->client_send_t_ns) && r.Get(&m->offset_estimate_ns) &&
          r.Get(&m->round_trip_estimate_ns)) ||
         Truncated("TimeSyncRequest", error);
}

bool Encode(const TimeSyncReply& m, ByteWriter& w, std::string*) {
  w.Put(m.client_send_t_ns);
  w.Put(m.server_receive_t_ns);
  w.Put(m.server_send_t_ns);
  return true;
}
bool Decode(ByteReader& r, TimeSyncReply* m, std::string* error) {
  return (r.Get(&m->client_send_t_ns) && r.Get(&m->server_receive_t_ns) &&
          r.Get(&m->server_send_t_ns)) ||
         Truncated("TimeSyncReply", error);
}

// Status and Error: u16 code, string text.
bool Encode(const StatusMessage& m, ByteWriter& w, std::string* error) {
  if (!CheckString(m.text, kMaxTextBytes, "Status text", error)) return false;
  w.Put(static_cast<uint16_t>(m.code));
  w.PutString(m.text);
  return true;
}
bool Decode(ByteReader& r, StatusMessage* m, std::string* error) {
  uint16_t code = 0;
  if (!r.Get(&code)) return Truncated("Status", error);
  if (code > static_cast<uint16_t>(StatusCode::kInfo)) {
    return Fail(error, "Status: unknown code " + std::to_string(code));
  }
  m->code = static_cast<StatusCode>(code);
  return GetString(r, &m->text, kMaxTextBytes, "Status text", error);
}

bool Encode(const ErrorMessage& m, ByteWriter& w, std::string* error) {
  if (!CheckString(m.text, kMaxTextBytes, "Error text", error)) return false;
  w.Put(static_cast<uint16_t>(m.code));
  w.PutString(m.text);
  return true;
}
bool Decode(ByteReader& r, ErrorMessage* m, std::string* error) {
  uint16_t code = 0;
  if (!r.Get(&code)) return Truncated("Error", error);
  if (code < static_cast<uint16_t>(ErrorCode::kVersionMismatch) ||
      code > static_cast<uint16_t>(ErrorCode::kInternal)) {
    return Fail(error, "Error: unknown code " + std::to_string(code));
  }
  m->code = static_cast<ErrorCode>(code);
  return GetString(r, &m->text, kMaxTextBytes, "Error text", error);
}

bool Encode(const Control& m, ByteWriter& w, std::string*) {
  w.Put(static_cast<uint16_t>(m.command));
  return true;
}
bool Decode(ByteReader& r, Control* m, std::string* error) {
  uint16_t command = 0;
  if (!r.Get(&command)) return Truncated("Control", error);
  if (command < 1 || command > 2) return Fail(error, "Control: unknown command " + std::to_string(command));
  m->command = static_cast<ControlCommand>(command);
  return true;
}

}  // namespace mocap::protocol::payloads
