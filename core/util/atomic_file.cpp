#include "core/util/atomic_file.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include <atomic>
#include <filesystem>

namespace de {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMkstempSuffix = 6;  // the XXXXXX that mkstemp replaces

std::string temporary_template(const std::string& file_name) {
  return "." + file_name + std::string(kTemporaryMarker) + std::string(kMkstempSuffix, 'X');
}

// Consumes one or more decimal digits from the front of `s`.
bool take_digits(std::string_view& s) {
  std::size_t n = 0;
  while (n < s.size() && s[n] >= '0' && s[n] <= '9') ++n;
  s.remove_prefix(n);
  return n > 0;
}

bool is_alphanumeric(char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }

// What follows the marker in temporary_path_beside(): "PID-N" and the target's extension
// (nothing, or a dot and no further dot, as std::filesystem splits it).
bool is_counter_tail(std::string_view tail) {
  if (!take_digits(tail) || tail.empty() || tail.front() != '-') return false;
  tail.remove_prefix(1);
  if (!take_digits(tail)) return false;
  return tail.empty() || (tail.front() == '.' && tail.find('.', 1) == std::string_view::npos);
}

// What follows the marker in AtomicFile's name: mkstemp's six letters and digits (the
// characters glibc and musl use).
bool is_mkstemp_tail(std::string_view tail) {
  if (tail.size() != kMkstempSuffix) return false;
  for (const char c : tail)
    if (!is_alphanumeric(c)) return false;
  return true;
}

}  // namespace

std::string temporary_path_beside(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  const std::string name = "." + p.stem().string() + std::string(kTemporaryMarker) + std::to_string(::getpid()) + "-" +
                           std::to_string(counter++) + p.extension().string();
  return (p.has_parent_path() ? p.parent_path() / name : fs::path(name)).string();
}

bool is_temporary_name(const std::string& file_name) {
  const std::string_view name(file_name);
  if (name.empty() || name.front() != '.' || name.find('/') != std::string_view::npos) return false;
  // The target's own name may contain the marker too, so every place it occurs is a candidate.
  for (std::size_t at = name.find(kTemporaryMarker, 1); at != std::string_view::npos; at = name.find(kTemporaryMarker, at + 1)) {
    if (at < 2) continue;  // the target's name (or stem) is never empty
    const std::string_view tail = name.substr(at + kTemporaryMarker.size());
    if (is_counter_tail(tail) || is_mkstemp_tail(tail)) return true;
  }
  return false;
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

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const fs::path target(path_);
  const std::string dir = target.has_parent_path() ? target.parent_path().string() : ".";
  std::string tmpl = dir + "/" + temporary_template(target.filename().string());
  fd_ = ::mkstemp(tmpl.data());
  if (fd_ < 0) throw FileError(path_ + ": cannot create a temporary file in " + dir + ": " + std::strerror(errno));
  tmp_path_ = tmpl;
  watch_ = std::make_unique<TemporaryFileWatch>(tmp_path_);
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_path_.empty()) ::unlink(tmp_path_.c_str());
  tmp_path_.clear();
  watch_.reset();
}

void AtomicFile::fail(const std::string& what) {
  const std::string why = std::strerror(errno);
  discard();
  throw FileError(path_ + ": " + what + ": " + why);
}

void AtomicFile::append(const void* data, std::size_t bytes) {
  if (fd_ < 0) throw FileError(path_ + ": file already committed or failed");
  const auto* p = static_cast<const unsigned char*>(data);
  while (bytes > 0) {
    const ssize_t put = ::write(fd_, p, bytes);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) fail("write failed");
    p += put;
    bytes -= std::size_t(put);
    size_ += std::uint64_t(put);
  }
}

void AtomicFile::overwrite(std::uint64_t offset, const void* data, std::size_t bytes) {
  if (fd_ < 0) throw FileError(path_ + ": file already committed or failed");
  if (offset + bytes > size_) throw FileError(path_ + ": overwrite beyond the bytes written");
  if (::pwrite(fd_, data, bytes, off_t(offset)) != ssize_t(bytes)) fail("write failed");
}

void AtomicFile::commit() {
  if (fd_ < 0) throw FileError(path_ + ": file already committed or failed");
  if (::fsync(fd_) != 0) fail("flushing to disk failed");
  ::fchmod(fd_, 0644);
  if (::close(fd_) != 0) {
    fd_ = -1;
    fail("closing failed");
  }
  fd_ = -1;
  const std::string tmp = std::move(tmp_path_);
  tmp_path_.clear();
  move_into_place(tmp, path_);  // removes tmp if it fails
  watch_.reset();
}

void write_file_atomically(const std::string& path, const void* data, std::size_t bytes) {
  AtomicFile file(path);
  file.append(data, bytes);
  file.commit();
}

namespace {

// The watched paths, for a signal handler: fixed buffers, each claimed and released by its
// flag, so the handler reads no memory that is being allocated or freed.
constexpr int kWatchSlots = 8;
constexpr std::size_t kWatchPath = 4096;
struct WatchSlot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 watched
  char path[kWatchPath];
};
WatchSlot watch_slots[kWatchSlots];

extern "C" void remove_watched_and_end(int signal_number) {
  for (WatchSlot& w : watch_slots)
    if (w.state.load() == 2) ::unlink(w.path);  // async-signal-safe
  ::signal(signal_number, SIG_DFL);
  ::raise(signal_number);
}

}  // namespace

TemporaryFileWatch::TemporaryFileWatch(const std::string& path) {
  if (path.size() >= kWatchPath) return;
  for (int n = 0; n < kWatchSlots; ++n) {
    int expected = 0;
    if (!watch_slots[n].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(watch_slots[n].path, path.c_str(), path.size() + 1);
    watch_slots[n].state.store(2);
    slot_ = n;
    return;
  }
}

TemporaryFileWatch::~TemporaryFileWatch() {
  if (slot_ >= 0) watch_slots[slot_].state.store(0);
}

void remove_temporaries_on_signal() {
  for (int s : {SIGTERM, SIGINT, SIGHUP}) ::signal(s, remove_watched_and_end);
}

}  // namespace de
