// Fuzz inputs as files, for readers that take a path: one memory-backed file per process
// (memfd), rewritten for every input, named by its /proc/self/fd path. No disk I/O, nothing
// left behind.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace de::fuzz {

class InputFile {
 public:
  explicit InputFile(const char* name) : fd_(::memfd_create(name, 0)) {
    if (fd_ < 0) throw std::runtime_error("memfd_create failed");
  }
  ~InputFile() { ::close(fd_); }
  // Makes the file hold exactly these bytes; returns its path.
  std::string hold(const std::uint8_t* data, std::size_t size) {
    if (::ftruncate(fd_, 0) != 0) throw std::runtime_error("ftruncate failed");
    for (std::size_t done = 0; done < size;) {
      const ssize_t put = ::pwrite(fd_, data + done, size - done, off_t(done));
      if (put <= 0) throw std::runtime_error("pwrite failed");
      done += std::size_t(put);
    }
    return "/proc/self/fd/" + std::to_string(fd_);
  }

 private:
  int fd_;
};

}  // namespace de::fuzz
