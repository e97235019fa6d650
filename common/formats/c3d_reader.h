// Reader of C3D motion-capture files (https://www.c3d.org) into a MarkerTake.
//
// Supported: integer and float point storage (sign of POINT:SCALE); Intel, DEC (VAX floats) and
// MIPS (big-endian) processor types; POINT:USED, POINT:LABELS (+ LABELS2, LABELS3, ...),
// POINT:RATE, POINT:UNITS (mm, cm -> mm, m), POINT:DATA_START; analog samples are skipped.
// Only the first POINT:USED labels count. Labels lose any "subject:" prefix and trailing spaces
// (StripSubjectPrefix); a missing or empty label becomes "M<index>" (1-based).
//
// Units and frames: positions are as stored (after the integer scale), in take.units, in the
// file's own frame (C3D takes are Z up: take.up_axis = kZ). A point at exactly (0,0,0) or with a
// negative residual word is missing: NaN. take.first_frame is the header's first frame number.
//
// Limits: the whole file is read into memory, at most kMaxC3dBytes; at most kMaxMarkers points.
// Every offset and size is checked against the bytes actually present before it is used.
// Threading: pure functions; reentrant.
// Failure: an Error naming `source_name` and what is wrong ("walk.c3d: truncated: 316 frames of
// 656 bytes need 214976 bytes, the file has 1000"); never a crash on bad bytes.
#pragma once

#include <cstddef>
#include <istream>
#include <string>
#include <string_view>

#include "common/formats/marker_take.h"
#include "common/util/status.h"

namespace mocap {

constexpr std::size_t kMaxC3dBytes = std::size_t{1} << 30;  // 1 GiB

// Parses a whole C3D file held in `bytes`.
StatusOr<MarkerTake> ParseC3d(std::string_view bytes, const std::string& source_name);
// Reads `in` to its end (at most kMaxC3dBytes) and parses it.
StatusOr<MarkerTake> ReadC3d(std::istream& in, const std::string& source_name);
StatusOr<MarkerTake> ReadC3dFile(const std::string& path);

}  // namespace mocap
