// lyapcert fuzz targets: the input bytes as a file the readers can open by
// path (an anonymous memory file, /proc/self/fd/N: no disk, no cleanup).
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "lyapcert/dataset.h"

namespace lyapcert::fuzz {

// The columns a target reads, from the mode byte's bits 0-1 (shared by the CSV
// and the row-parser targets, so their corpora exercise the same layouts):
// positions r,x / errors e / two axes with rates / a constant reference.
inline ColumnSpec ColumnsForMode(unsigned mode) {
  ColumnSpec columns;
  switch (mode & 3) {
    case 0:
      columns.reference = {"r"};
      columns.state = {"x"};
      break;
    case 1:
      columns.error = {"e"};
      break;
    case 2:
      columns.error = {"e1", "e2"};
      columns.error_rate = {"de1", "de2"};
      break;
    default:
      columns.time = "t";
      columns.reference = {"10"};
      columns.state = {"x"};
      break;
  }
  return columns;
}

class MemoryFile {
 public:
  MemoryFile(const std::uint8_t* data, std::size_t size) {
    fd_ = ::memfd_create("lyapcert-fuzz", MFD_CLOEXEC);
    if (fd_ < 0) {
      std::perror("memfd_create");
      std::abort();
    }
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::write(fd_, data + done, size - done);
      if (n <= 0) {
        std::perror("write");
        std::abort();
      }
      done += static_cast<std::size_t>(n);
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemoryFile() { ::close(fd_); }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace lyapcert::fuzz
