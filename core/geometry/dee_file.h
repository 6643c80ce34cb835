// Reader and writer of .dee files (protocol/dee-format.md).
//
// The reader checks the header, metadata and element index when it opens a file, and each
// element's block when that element is loaded, so a server can open a large file and load only
// the elements a scene asks for. Every problem is a DeeError naming the file, the element and the
// field; no byte sequence makes it crash or allocate more than the file's size.
//
// The writer streams elements to a temporary file next to the target and renames it over the
// target in finish(): an interrupted write never leaves a half file under the target name.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

#include "core/geometry/element.h"
#include "core/util/atomic_file.h"

namespace de {

class DeeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What the element index says of one element, before its samples are read.
struct DeeElementInfo {
  std::uint64_t id = 0;
  std::uint64_t block_offset = 0;
  std::uint32_t sample_count = 0;
  std::uint32_t block_crc = 0;
  double phi_min = 0, phi_max = 0;
  Vec3d origin;
  std::uint64_t grid_points = 0;
};

class DeeReader {
 public:
  // `label`: how messages name the file (default: its path), e.g. a name relative to a folder
  // whose location is nobody else's business.
  explicit DeeReader(std::string path, std::string label = {});
  ~DeeReader();
  DeeReader(const DeeReader&) = delete;
  DeeReader& operator=(const DeeReader&) = delete;

  const std::string& path() const { return path_; }
  double cell_size() const { return cell_size_; }
  const std::string& metadata() const { return metadata_; }
  std::uint64_t sample_count() const { return sample_count_; }
  // Sorted by increasing id.
  const std::vector<DeeElementInfo>& index() const { return index_; }

  // Position in index() of the element with this id.
  std::optional<std::size_t> find(std::uint64_t id) const;
  // Reads, checks and decodes one element.
  Element load(std::size_t position) const;
  DataSet load_all() const;

 private:
  void read_header_and_index();  // the constructor's checks; throws DeeError
  void read_exact(std::uint64_t offset, void* dst, std::size_t bytes, const char* what) const;
  [[noreturn]] void fail(const std::string& what) const;
  [[noreturn]] void fail_element(std::size_t position, const std::string& what) const;

  std::string path_, label_;
  int fd_ = -1;
  std::uint64_t file_size_ = 0;
  double cell_size_ = 1;
  std::string metadata_;
  std::uint64_t sample_count_ = 0;
  std::vector<DeeElementInfo> index_;
};

class DeeWriter {
 public:
  DeeWriter(std::string path, double cell_size = 1.0, std::string metadata = {});
  ~DeeWriter();  // discards the temporary file unless finish() succeeded
  DeeWriter(const DeeWriter&) = delete;
  DeeWriter& operator=(const DeeWriter&) = delete;

  // Checks the element (check_element with q1 and q2, unique id) and appends its block.
  void add(const Element& e);
  // Writes the index and header, flushes, and renames the file into place.
  void finish();

 private:
  void append(const void* src, std::size_t bytes);  // FileError becomes DeeError

  std::string path_;
  std::unique_ptr<AtomicFile> file_;  // null once finished or failed
  double cell_size_;
  std::string metadata_;
  std::uint64_t sample_count_ = 0;
  std::vector<DeeElementInfo> index_;
  std::unordered_set<std::uint64_t> ids_;
};

void write_dee(const std::string& path, const DataSet& data);
DataSet read_dee(const std::string& path);

// The element a reader would return for e after a write: centres rounded to float relative to
// the first centre, q1 rounded through the octahedral code, q2 = tangent × q1. Used by the
// writer to check what it stores, and by tests to compare round trips.
Element dee_round_trip(const Element& e);

}  // namespace de
