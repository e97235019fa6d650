// Contract checks. A broken contract (a programming error, not bad input) throws
// std::logic_error with the file, line and condition. Bad input is reported through return
// values (std::optional, Status) by the parsers, never through these macros.
#pragma once

#include <sstream>
#include <stdexcept>

#define MOCAP_CHECK(cond)                                                          \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      std::ostringstream mocap_check_oss;                                          \
      mocap_check_oss << __FILE__ << ":" << __LINE__ << ": check failed: " #cond; \
      throw std::logic_error(mocap_check_oss.str());                               \
    }                                                                              \
  } while (0)
