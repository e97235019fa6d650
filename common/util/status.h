// StatusOr<T>: a value, or a human-readable error naming what failed and where
// ("cam0.yaml: key 'camera_matrix': expected a 3x3 matrix"). Used by every reader of untrusted
// input; callers print error() as is.
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "common/util/check.h"

namespace mocap {

struct Error {
  std::string message;
};

template <typename T>
class StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  StatusOr(Error error) : error_(std::move(error.message)) {}  // NOLINT

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const std::string& error() const { return error_; }

  const T& value() const& {
    MOCAP_CHECK(ok());
    return *value_;
  }
  T& value() & {
    MOCAP_CHECK(ok());
    return *value_;
  }
  T&& value() && {
    MOCAP_CHECK(ok());
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  std::optional<T> value_;
  std::string error_;
};

// For operations that return nothing but may fail.
struct Ok {};
using Status = StatusOr<Ok>;
inline Status OkStatus() { return Ok{}; }

}  // namespace mocap
