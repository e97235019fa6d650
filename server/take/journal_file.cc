#include "server/take/journal_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace mocap::take {
namespace {
Error SystemError(const std::string& path, const char* what) {
  return Error{path + ": " + what + ": " + std::strerror(errno)};
}
}  // namespace

StatusOr<std::unique_ptr<JournalFile>> JournalFile::Create(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return SystemError(path, "cannot create the journal");
  return std::unique_ptr<JournalFile>(new JournalFile(fd, path));
}

JournalFile::~JournalFile() {
  if (fd_ >= 0) ::close(fd_);
}

Status JournalFile::Append(const uint8_t* data, size_t size) {
  if (fd_ < 0) return Error{path_ + ": journal is closed"};
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return SystemError(path_, "cannot write the journal");
    }
    data += n;
    size -= static_cast<size_t>(n);
    bytes_ += static_cast<uint64_t>(n);
  }
  return OkStatus();
}

Status JournalFile::Sync() {
  if (fd_ < 0) return Error{path_ + ": journal is closed"};
  if (::fdatasync(fd_) != 0) return SystemError(path_, "fdatasync failed");
  return OkStatus();
}

Status JournalFile::Close() {
  if (fd_ < 0) return OkStatus();
  Status synced = Sync();
  const int rc = ::close(fd_);
  fd_ = -1;
  if (!synced.ok()) return synced;
  if (rc != 0) return SystemError(path_, "close failed");
  return OkStatus();
}

StatusOr<std::unique_ptr<MappedFile>> MappedFile::Open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return SystemError(path, "cannot open");
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    Error e = SystemError(path, "cannot stat");
    ::close(fd);
    return e;
  }
  const size_t size = static_cast<size_t>(st.st_size);
  if (size == 0) {
    ::close(fd);
    return std::unique_ptr<MappedFile>(new MappedFile(nullptr, 0));
  }
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) return SystemError(path, "cannot map");
  return std::unique_ptr<MappedFile>(new MappedFile(static_cast<const uint8_t*>(map), size));
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(const_cast<uint8_t*>(data_), size_);
}

}  // namespace mocap::take
