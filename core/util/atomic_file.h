// Writing files so that a crash or a failed write never leaves a half file under the final
// name: write to a temporary name in the same folder, then rename it into place.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace de {

class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A fresh name beside `path` (same folder, so the rename is atomic) that keeps its extension,
// for libraries that choose a format by extension.
std::string temporary_path_beside(const std::string& path);

// Renames `tmp` to `path`; on failure removes `tmp` and throws FileError naming `path`.
void move_into_place(const std::string& tmp, const std::string& path);

// Removes `tmp` if it exists, ignoring errors (for cleanup paths).
void discard_temporary(const std::string& tmp) noexcept;

// Writes bytes to `path` atomically.
void write_file_atomically(const std::string& path, const void* data, std::size_t bytes);

}  // namespace de
