#include "common/protocol/codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/protocol/wire.h"
#include "tests/testing/synthetic_cameras.h"

namespace mocap::protocol {
namespace {

using Bytes = std::vector<uint8_t>;

Camera TestCamera() {
  Camera c = testing::LookAtCamera({4, 1, 2}, {0, 0, 1}, 612.5, {-0.2, 0.05, 0.001, -0.002, 0.01});
  c.intrinsics.skew = 0.25;
  c.units = LengthUnit::kMillimetre;
  c.translation_cam_from_world *= 1000;
  c.rms_px = 0.31;
  return c;
}

MarkerSet TestMarkerSet() {
  MarkerSet s;
  s.names = {"LFHD", "RFHD", "C7"};
  s.bones = {{0, 1}, {1, 2}};
  s.reference = 2;
  return s;
}

Frame2D TestFrame() {
  Frame2D f;
  f.camera_id = 3;
  f.sequence = 123456789012ull;
  f.capture_t_ns = -42;
  f.points = {{0, 1.5, 2.25, 9.5f}, {kUnlabeled, 639.75, 0.125, 3.0f}};
  return f;
}

// Header for hand-made frames.
Bytes Header(uint16_t version, uint16_t type, uint32_t length) {
  Bytes out;
  ByteWriter w(&out);
  for (uint8_t b : kMagic) w.Put(b);
  w.Put(version);
  w.Put(type);
  w.Put(length);
  return out;
}

DecodeResult Roundtrip(const Message& m) {
  const Bytes bytes = Encode(m);
  EXPECT_FALSE(bytes.empty());
  DecodeResult r = Decode(bytes);
  EXPECT_EQ(r.status, DecodeStatus::kComplete) << r.error;
  EXPECT_EQ(r.bytes_consumed, bytes.size());
  EXPECT_EQ(r.message.index(), m.index());
  return r;
}

TEST(Codec, HeaderLayoutIsLittleEndian) {
  const Bytes bytes = Encode(EndOfStream{0x0102030405060708ull});
  const Bytes expected = {'M', 'O', 'C', 'P', 2, 0, 5, 0, 8, 0, 0, 0, 8, 7, 6, 5, 4, 3, 2, 1};
  EXPECT_EQ(bytes, expected);
}

TEST(Codec, RoundtripsHello) {
  const DecodeResult r = Roundtrip(Hello{"cam0", 7, kProtocolVersion, "secret"});
  const auto& h = std::get<Hello>(r.message);
  EXPECT_EQ(h.client_name, "cam0");
  EXPECT_EQ(h.camera_id, 7u);
  EXPECT_EQ(h.access_token, "secret");
}

TEST(Codec, RoundtripsTheFullCamera) {
  const Camera c = TestCamera();
  const DecodeResult r = Roundtrip(Calibration{c});
  const Camera& d = std::get<Calibration>(r.message).camera;
  EXPECT_EQ(d.image_width, 640);
  EXPECT_EQ(d.image_height, 480);
  EXPECT_EQ(d.intrinsics.K(), c.intrinsics.K());
  EXPECT_EQ(d.intrinsics.skew, 0.25);
  EXPECT_EQ(d.distortion.k1, c.distortion.k1);
  EXPECT_EQ(d.distortion.p2, c.distortion.p2);
  EXPECT_EQ(d.distortion.k3, c.distortion.k3);
  EXPECT_EQ(d.rotation_cam_from_world, c.rotation_cam_from_world);
  EXPECT_EQ(d.translation_cam_from_world, c.translation_cam_from_world);
  EXPECT_EQ(d.units, LengthUnit::kMillimetre);
  ASSERT_TRUE(d.rms_px);
  EXPECT_EQ(*d.rms_px, 0.31);
}

TEST(Codec, RoundtripsMarkerSetFrameAndTheRest) {
  const DecodeResult s = Roundtrip(MarkerSetMessage{TestMarkerSet()});
  EXPECT_EQ(std::get<MarkerSetMessage>(s.message).marker_set, TestMarkerSet());
  const Frame2D f = TestFrame();
  const DecodeResult fr = Roundtrip(f);
  const auto& g = std::get<Frame2D>(fr.message);
  EXPECT_EQ(g.camera_id, f.camera_id);
  EXPECT_EQ(g.sequence, f.sequence);
  EXPECT_EQ(g.capture_t_ns, f.capture_t_ns);
  ASSERT_EQ(g.points.size(), 2u);
  EXPECT_EQ(g.points[1].marker_index, kUnlabeled);
  EXPECT_EQ(g.points[1].x, 639.75);
  EXPECT_EQ(g.points[0].area_px, 9.5f);
  const DecodeResult t = Roundtrip(TimeSyncReply{1, -2, 3});
  EXPECT_EQ(std::get<TimeSyncReply>(t.message).server_receive_t_ns, -2);
  const DecodeResult q = Roundtrip(TimeSyncRequest{5, -6, 7});
  EXPECT_EQ(std::get<TimeSyncRequest>(q.message).offset_estimate_ns, -6);
  const DecodeResult st = Roundtrip(StatusMessage{StatusCode::kMarkerSetAlreadyInitialized, "cam1"});
  EXPECT_EQ(std::get<StatusMessage>(st.message).text, "cam1");
  const DecodeResult e = Roundtrip(ErrorMessage{ErrorCode::kBadToken, "no"});
  EXPECT_EQ(std::get<ErrorMessage>(e.message).code, ErrorCode::kBadToken);
  const DecodeResult c = Roundtrip(Control{ControlCommand::kStopRecording});
  EXPECT_EQ(std::get<Control>(c.message).command, ControlCommand::kStopRecording);
}

TEST(Codec, DecodesOneFrameAtATimeFromAStream) {
  Bytes stream;
  ASSERT_TRUE(EncodeTo(Hello{"a", 1, kProtocolVersion, ""}, &stream));
  const size_t first = stream.size();
  ASSERT_TRUE(EncodeTo(TestFrame(), &stream));
  const DecodeResult r = Decode(stream);
  ASSERT_EQ(r.status, DecodeStatus::kComplete);
  EXPECT_EQ(r.bytes_consumed, first);
  const DecodeResult s = Decode(stream.data() + first, stream.size() - first);
  EXPECT_EQ(s.status, DecodeStatus::kComplete);
  EXPECT_TRUE(std::holds_alternative<Frame2D>(s.message));
}

TEST(CodecBadInput, EveryTruncationNeedsMore) {
  const Bytes bytes = Encode(Calibration{TestCamera()});
  for (size_t n = 0; n < bytes.size(); ++n) {
    EXPECT_EQ(Decode(bytes.data(), n).status, DecodeStatus::kNeedMore) << n << " bytes";
  }
}

TEST(CodecBadInput, GarbageIsBadFromTheFirstByte) {
  const Bytes garbage = {'G', 'E', 'T', ' ', '/'};
  const DecodeResult r = Decode(garbage.data(), 1);
  EXPECT_EQ(r.status, DecodeStatus::kBad);
  EXPECT_NE(r.error.find("magic"), std::string::npos) << r.error;
  const Bytes almost = {'M', 'O', 'C', 'X'};
  EXPECT_EQ(Decode(almost).status, DecodeStatus::kBad);
}

TEST(CodecBadInput, WrongVersionNamesBoth) {
  Bytes bytes = Encode(EndOfStream{1});
  bytes[4] = 9;
  const DecodeResult r = Decode(bytes.data(), kHeaderBytes);  // the header is enough
  ASSERT_EQ(r.status, DecodeStatus::kBad);
  EXPECT_EQ(r.error_code, ErrorCode::kVersionMismatch);
  EXPECT_EQ(r.peer_version, 9);
  EXPECT_NE(r.error.find("version 9"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("speaks 2"), std::string::npos) << r.error;
}

TEST(CodecBadInput, UnknownTypesAreBad) {
  for (uint16_t type : {0, 11, 0xffff}) {
    const DecodeResult r = Decode(Header(kProtocolVersion, type, 0));
    EXPECT_EQ(r.status, DecodeStatus::kBad) << type;
    EXPECT_NE(r.error.find("type"), std::string::npos) << r.error;
  }
}

TEST(CodecBadInput, OversizedPayloadIsBadFromTheHeaderAlone) {
  const DecodeResult r = Decode(Header(kProtocolVersion, 4, kMaxPayloadBytes + 1));
  ASSERT_EQ(r.status, DecodeStatus::kBad);
  EXPECT_NE(r.error.find("exceeds"), std::string::npos) << r.error;
  EXPECT_EQ(Decode(Header(kProtocolVersion, 4, kMaxPayloadBytes)).status, DecodeStatus::kNeedMore);
}

TEST(CodecBadInput, PointCountLyingAboutTheLength) {
  for (uint32_t claimed : {3u, 1u, kMaxPointsPerFrame + 1, 0xffffffffu}) {
    Bytes bytes = Encode(TestFrame());  // 2 points
    // The count sits after camera_id (4), sequence (8), capture time (8).
    ByteWriter(&bytes).PatchU32(kHeaderBytes + 20, claimed);
    const DecodeResult r = Decode(bytes);
    EXPECT_EQ(r.status, DecodeStatus::kBad) << claimed;
    EXPECT_NE(r.error.find("Frame2D"), std::string::npos) << r.error;
  }
}

TEST(CodecBadInput, PayloadLengthLyingAboutTheContent) {
  Bytes bytes = Encode(Hello{"cam0", 1, kProtocolVersion, ""});
  bytes.push_back(0);  // one byte of trailing junk inside the declared payload
  ByteWriter(&bytes).PatchU32(8, static_cast<uint32_t>(bytes.size() - kHeaderBytes));
  EXPECT_EQ(Decode(bytes).status, DecodeStatus::kBad);
  Bytes shorter = Encode(Hello{"cam0", 1, kProtocolVersion, ""});
  ByteWriter(&shorter).PatchU32(8, 3);  // the name's length says 4, the payload holds 3 bytes
  EXPECT_EQ(Decode(shorter).status, DecodeStatus::kBad);
}

TEST(CodecBadInput, StringsOverTheirLimit) {
  EXPECT_TRUE(Encode(Hello{std::string(kMaxNameBytes + 1, 'x'), 1, 1, ""}).empty());
  EXPECT_TRUE(Encode(Hello{"a", 1, 1, std::string(kMaxTokenBytes + 1, 't')}).empty());
  // Hand-made: a client name declaring 65 bytes.
  Bytes bytes = Header(kProtocolVersion, 1, 2 + 65 + 4 + 2 + 2);
  ByteWriter w(&bytes);
  w.PutString(std::string(65, 'x'));
  w.Put(uint32_t{0});
  w.Put(uint16_t{1});
  w.PutString("");
  const DecodeResult r = Decode(bytes);
  ASSERT_EQ(r.status, DecodeStatus::kBad);
  EXPECT_NE(r.error.find("client name"), std::string::npos) << r.error;
}

TEST(CodecBadInput, MarkerSetCountsAndNames) {
  Bytes bytes = Header(kProtocolVersion, 3, 2);
  ByteWriter(&bytes).Put(uint16_t{1000});  // 1000 names in 0 bytes
  EXPECT_EQ(Decode(bytes).status, DecodeStatus::kBad);
  Bytes many = Header(kProtocolVersion, 3, 2);
  ByteWriter(&many).Put(uint16_t{kMaxMarkerNames + 1});
  EXPECT_EQ(Decode(many).status, DecodeStatus::kBad);
  MarkerSet dup;
  dup.names = {"A", "A"};
  EXPECT_TRUE(Encode(MarkerSetMessage{dup}).empty());
  // A bone naming an unknown marker.
  Bytes bone = Header(kProtocolVersion, 3, 0);
  ByteWriter w(&bone);
  w.Put(uint16_t{1});
  w.PutString("A");
  w.Put(uint16_t{1});
  w.PutString("A");
  w.PutString("B");
  w.PutString("");
  ByteWriter(&bone).PatchU32(8, static_cast<uint32_t>(bone.size() - kHeaderBytes));
  const DecodeResult r = Decode(bone);
  ASSERT_EQ(r.status, DecodeStatus::kBad);
  EXPECT_NE(r.error.find("unknown marker"), std::string::npos) << r.error;
}

TEST(CodecBadInput, BadNumbersInPoints) {
  Frame2D f = TestFrame();
  f.points[0].x = std::nan("");
  EXPECT_EQ(Decode(Encode(f)).status, DecodeStatus::kBad);
  f = TestFrame();
  f.points[0].marker_index = kMerged;  // -2: a merged blob, accepted
  EXPECT_EQ(Decode(Encode(f)).status, DecodeStatus::kComplete);
  f.points[0].marker_index = -3;
  EXPECT_EQ(Decode(Encode(f)).status, DecodeStatus::kBad);
  f.points[0].marker_index = static_cast<int32_t>(kMaxMarkerNames);
  EXPECT_EQ(Decode(Encode(f)).status, DecodeStatus::kBad);
  Frame2D big;
  big.points.resize(kMaxPointsPerFrame + 1);
  EXPECT_TRUE(Encode(big).empty());
}

TEST(CodecBadInput, BadCalibration) {
  Camera c = TestCamera();
  c.rotation_cam_from_world(0, 0) = 5;
  const DecodeResult r = Decode(Encode(Calibration{c}));
  ASSERT_EQ(r.status, DecodeStatus::kBad);
  EXPECT_NE(r.error.find("Calibration"), std::string::npos) << r.error;
  c = TestCamera();
  c.image_width = 0;
  EXPECT_EQ(Decode(Encode(Calibration{c})).status, DecodeStatus::kBad);
  c = TestCamera();
  c.intrinsics.fx = std::nan("");
  EXPECT_EQ(Decode(Encode(Calibration{c})).status, DecodeStatus::kBad);
}

TEST(CodecBadInput, UnknownEnumValues) {
  Bytes status = Encode(StatusMessage{StatusCode::kOk, ""});
  status[kHeaderBytes] = 99;
  EXPECT_EQ(Decode(status).status, DecodeStatus::kBad);
  Bytes error = Encode(ErrorMessage{ErrorCode::kInternal, ""});
  error[kHeaderBytes] = 0;
  EXPECT_EQ(Decode(error).status, DecodeStatus::kBad);
  Bytes control = Encode(Control{});
  control[kHeaderBytes] = 7;
  EXPECT_EQ(Decode(control).status, DecodeStatus::kBad);
}

TEST(CodecBadInput, RandomBytesNeverCrashOrOverread) {
  std::mt19937 rng(7);
  const Bytes good = Encode(TestFrame());
  for (int i = 0; i < 20000; ++i) {
    Bytes b = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) b[rng() % b.size()] = static_cast<uint8_t>(rng());
    b.resize(rng() % (b.size() + 1));
    const DecodeResult r = Decode(b);
    if (r.status == DecodeStatus::kComplete) {
      EXPECT_LE(r.bytes_consumed, b.size());
    }
  }
}

}  // namespace
}  // namespace mocap::protocol
