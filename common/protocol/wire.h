// Little-endian, fixed-width byte writing and bounds-checked reading for the wire protocol.
//
// ByteWriter appends to a std::vector<uint8_t>. ByteReader reads from a borrowed buffer and never
// reads past its end: every Read* returns false (and leaves the reader failed) when the bytes are
// not there, so a parser can check once at the end. Doubles and floats travel as their IEEE-754
// bit patterns. Strings are a u16 byte count then the bytes (no terminator); the reader checks
// the count against the caller's limit and against the bytes left before allocating.
//
// Threading: plain values, bound to one thread. Nothing here throws on data.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace mocap::protocol {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>* out) : out_(out) {}

  template <typename T>
  void Put(T value) {
    static_assert(std::is_arithmetic_v<T>, "Put takes integers and floating-point values");
    using U = std::conditional_t<sizeof(T) == 8, uint64_t,
                                 std::conditional_t<sizeof(T) == 4, uint32_t,
                                                    std::conditional_t<sizeof(T) == 2, uint16_t,
                                                                       uint8_t>>>;
    U bits;
    std::memcpy(&bits, &value, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i) out_->push_back(static_cast<uint8_t>(bits >> (8 * i)));
  }
  // Callers check the length against the protocol limit before encoding.
  void PutString(const std::string& s) {
    Put(static_cast<uint16_t>(s.size()));
    out_->insert(out_->end(), s.begin(), s.end());
  }
  size_t size() const { return out_->size(); }
  // Overwrites 4 bytes at `offset` (the payload length, once the payload is written).
  void PatchU32(size_t offset, uint32_t value) {
    for (size_t i = 0; i < 4; ++i) (*out_)[offset + i] = static_cast<uint8_t>(value >> (8 * i));
  }

 private:
  std::vector<uint8_t>* out_;
};

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  template <typename T>
  bool Get(T* value) {
    static_assert(std::is_arithmetic_v<T>, "Get takes integers and floating-point values");
    if (!Need(sizeof(T))) return false;
    uint64_t bits = 0;
    for (size_t i = 0; i < sizeof(T); ++i) bits |= uint64_t{data_[pos_ + i]} << (8 * i);
    pos_ += sizeof(T);
    if constexpr (sizeof(T) == 8) {
      std::memcpy(value, &bits, 8);
    } else if constexpr (sizeof(T) == 4) {
      const uint32_t b = static_cast<uint32_t>(bits);
      std::memcpy(value, &b, 4);
    } else if constexpr (sizeof(T) == 2) {
      const uint16_t b = static_cast<uint16_t>(bits);
      std::memcpy(value, &b, 2);
    } else {
      const uint8_t b = static_cast<uint8_t>(bits);
      std::memcpy(value, &b, 1);
    }
    return true;
  }
  // Fails when the declared length exceeds `max_length` or the bytes left.
  bool GetString(std::string* s, size_t max_length) {
    uint16_t length = 0;
    if (!Get(&length)) return false;
    if (length > max_length || !Need(length)) return Fail();
    s->assign(reinterpret_cast<const char*>(data_ + pos_), length);
    pos_ += length;
    return true;
  }
  bool ok() const { return ok_; }
  size_t position() const { return pos_; }
  size_t remaining() const { return size_ - pos_; }

 private:
  bool Need(size_t n) {
    if (!ok_ || n > size_ - pos_) return Fail();
    return true;
  }
  bool Fail() {
    ok_ = false;
    return false;
  }
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace mocap::protocol
