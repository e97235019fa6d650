// Fixed-point text for take files: enough digits for micrometres in either unit.
#pragma once

#include <cstdio>
#include <string>

namespace mocap {

inline std::string FormatCoordinate(double value) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%.6f", value);
  return buffer;
}

inline std::string FormatTime(double seconds) {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), "%.6f", seconds);
  return buffer;
}

}  // namespace mocap
