#include "core/util/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

namespace de {

namespace fs = std::filesystem;

std::string temporary_path_beside(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const std::string name = "." + p.stem().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                           std::to_string(counter++) + p.extension().string();
  return (p.has_parent_path() ? p.parent_path() / name : fs::path(name)).string();
}

void discard_temporary(const std::string& tmp) noexcept {
  std::error_code ec;
  fs::remove(tmp, ec);
}

void move_into_place(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    discard_temporary(tmp);
    throw FileError(path + ": cannot move the finished file into place: " + ec.message());
  }
}

void write_file_atomically(const std::string& path, const void* data, std::size_t bytes) {
  const std::string tmp = temporary_path_beside(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), std::streamsize(bytes));
    out.flush();
    if (!out) {
      discard_temporary(tmp);
      throw FileError(path + ": cannot write");
    }
  }
  move_into_place(tmp, path);
}

}  // namespace de
