// Writing files so that a crash or a failed write never leaves a half file under the final
// name: write to a temporary name in the same folder, then rename it into place.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

namespace de {

class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What every temporary name carries after the target's name; the makers below and
// is_temporary_name() share it, so a cleanup recognises exactly what a crash can leave.
inline constexpr std::string_view kTemporaryMarker = ".tmp-";

// A fresh name beside `path` (same folder, so the rename is atomic) that keeps its extension,
// for libraries that choose a format by extension: ".STEM.tmp-PID-N.EXT".
std::string temporary_path_beside(const std::string& path);

// Whether a file name (no folder) is one that temporary_path_beside() or AtomicFile makes, so
// that what a killed process left behind can be removed without touching anything else.
bool is_temporary_name(const std::string& file_name);

// Renames `tmp` to `path`; on failure removes `tmp` and throws FileError naming `path`.
void move_into_place(const std::string& tmp, const std::string& path);

// Removes `tmp` if it exists, ignoring errors (for cleanup paths).
void discard_temporary(const std::string& tmp) noexcept;

class TemporaryFileWatch;

// A file being written under a temporary name beside its target (".NAME.tmp-XXXXXX", six
// characters from mkstemp). commit() flushes it to disk and renames it into place; destroyed
// uncommitted (an error, an exception), it is removed, so the target is either untouched or
// complete. Errors throw FileError naming the target.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Appends bytes; overwrites bytes already written at `offset` (a header written last).
  void append(const void* data, std::size_t bytes);
  void overwrite(std::uint64_t offset, const void* data, std::size_t bytes);
  std::uint64_t size() const { return size_; }
  // fsync, mode 0644, close, rename into place.
  void commit();
  const std::string& path() const { return path_; }

 private:
  void fail(const std::string& what);  // discards, then throws
  void discard() noexcept;
  std::string path_, tmp_path_;
  std::unique_ptr<TemporaryFileWatch> watch_;  // the temporary file, for a termination signal
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// A temporary file that a termination signal must not leave behind: while one of these lives,
// SIGTERM, SIGINT or SIGHUP (what mpirun and srun send the other ranks when one dies, and what
// scancel sends) removes the file before the process ends, once remove_temporaries_on_signal()
// has installed the handlers. At most 8 at a time; paths up to 4095 bytes (longer ones are not
// watched).
class TemporaryFileWatch {
 public:
  explicit TemporaryFileWatch(const std::string& path);
  ~TemporaryFileWatch();
  TemporaryFileWatch(const TemporaryFileWatch&) = delete;
  TemporaryFileWatch& operator=(const TemporaryFileWatch&) = delete;

 private:
  int slot_ = -1;
};
void remove_temporaries_on_signal();

// Writes bytes to `path` atomically.
void write_file_atomically(const std::string& path, const void* data, std::size_t bytes);

}  // namespace de
