// The journal on disk: an append-only file written with write(2), and a read-only mapping of a
// journal for the scanner (journal_format.h).
//
// Durability: Append() hands the bytes to the kernel with write(2) before it returns, so a
// SIGKILL of the process loses nothing appended; Sync() (fdatasync) makes them survive a power
// cut too. The recorder calls Sync() on a cadence (take_recorder.h) and when a take stops.
// Threading: a JournalFile is bound to one thread (the recorder's). MappedFile is immutable.
// Failure: an Error naming the path and the system's reason (errno).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/util/status.h"

namespace mocap::take {

class JournalFile {
 public:
  // Creates `path`, which must not exist yet.
  static StatusOr<std::unique_ptr<JournalFile>> Create(const std::string& path);
  ~JournalFile();
  JournalFile(const JournalFile&) = delete;
  JournalFile& operator=(const JournalFile&) = delete;

  Status Append(const uint8_t* data, size_t size);
  Status Append(const std::vector<uint8_t>& bytes) { return Append(bytes.data(), bytes.size()); }
  Status Sync();
  Status Close();  // Sync() then close(2); the destructor closes without syncing
  uint64_t bytes_written() const { return bytes_; }
  const std::string& path() const { return path_; }

 private:
  JournalFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::string path_;
  uint64_t bytes_ = 0;
};

// A whole file mapped read-only (an empty file maps to size 0).
class MappedFile {
 public:
  static StatusOr<std::unique_ptr<MappedFile>> Open(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }

 private:
  MappedFile(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
};

}  // namespace mocap::take
