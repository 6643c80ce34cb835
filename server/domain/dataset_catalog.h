// The data sets a server holds: every `.dee` file in its data folder, named by the file's stem.
// A file's header and element index are read when it is first asked for (its samples only when
// a scene needs them); a file that fails to open is listed with its error and serves nothing.
// Names come from the folder listing only, never from a request, and only regular files (or
// links to regular files within the folder) are listed, so no request can reach a file outside
// it. Messages name files relative to the folder. A file changed on disk (replaced, rewritten)
// is noticed when it is next asked for and served afresh as a new version: one Dataset object
// stands for one version, and scenes are cached per version.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/geometry/dee_file.h"
#include "core/geometry/element_stats.h"
#include "protocol/cpp/responses.h"
#include "server/domain/element_query.h"

namespace de {

// Which file, and which state of it: a replaced file has another inode, one rewritten in place
// another size or modification time.
struct FileIdentity {
  std::uint64_t device = 0, inode = 0, bytes = 0;
  std::int64_t modified_ns = 0;
  bool operator==(const FileIdentity&) const = default;
};
// The identity of the file at `path` (following links), or nullopt if it is not a regular file.
std::optional<FileIdentity> identity_of(const std::filesystem::path& path);

class Dataset {
 public:
  // `label`: how messages name the file (relative to the data folder).
  Dataset(std::string name, std::filesystem::path path, std::string label);

  const std::string& name() const { return name_; }
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t file_bytes() const { return identity_.bytes; }
  // Distinct for every Dataset object made in this process: a cache key for this version.
  std::uint64_t version() const { return version_; }
  // Whether the file on disk is still the one this object stands for.
  bool is_current() const;

  // Throws DeeError (the file is bad) naming the file.
  const DeeReader& reader() const;
  const std::vector<ElementStats>& stats() const;
  // Every element's centre line, read from the file on the first spatial query only.
  const CentreLines& centre_lines() const;
  // The box around every sample centre (from centre_lines()); none without elements.
  std::optional<AxisBox> centre_bounds() const;
  // The file's problem, if opening it failed.
  std::optional<std::string> error() const;
  // What GET /datasets tells of it (opens the file, if not yet open).
  DatasetDescription description() const;

 private:
  std::string name_;
  std::filesystem::path path_;
  std::string label_;
  FileIdentity identity_;
  std::uint64_t version_;
  mutable std::once_flag open_once_, stats_once_, lines_once_;
  mutable CentreLines lines_;
  mutable std::unique_ptr<DeeReader> reader_;
  mutable std::optional<std::string> error_;
  mutable std::vector<ElementStats> stats_;
};

// A valid data-set name: letters, digits, '.', '_', '-'; not starting with '.'.
bool is_dataset_name(const std::string& name);

class DatasetCatalog {
 public:
  // Throws std::runtime_error if `dir` is not a readable folder.
  explicit DatasetCatalog(std::filesystem::path dir);

  // Looks at the folder again: new files appear, removed ones go, changed ones are new versions
  // (what unchanged ones have loaded stays).
  void rescan();
  std::vector<std::shared_ptr<const Dataset>> list() const;
  // The current version of a data set (looking again if its file changed), or nullptr.
  std::shared_ptr<const Dataset> find(const std::string& name);

 private:
  std::shared_ptr<const Dataset> find_listed(const std::string& name) const;
  // The file a directory entry stands for, if it may be served: a regular file, or a link to one
  // inside the folder.
  bool may_serve(const std::filesystem::directory_entry& entry) const;
  // One line on stderr for a .dee file the folder holds but the server does not serve.
  void report_skipped(const std::string& file, const std::string& why);

  std::filesystem::path dir_, canonical_dir_;
  mutable std::mutex lock_;
  std::vector<std::shared_ptr<const Dataset>> sets_;  // sorted by name
  std::set<std::string> reported_;                    // skipped files already reported
};

}  // namespace de
