// The data sets a server holds: every `.dee` file in its data folder, named by the file's stem.
// A file's header and element index are read when it is first asked for (its samples only when
// a scene needs them); a file that fails to open is listed with its error and serves nothing.
// Names come from the folder listing only, never from a request, so no request can reach a file
// outside the folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry/dee_file.h"
#include "core/geometry/element_stats.h"
#include "protocol/cpp/responses.h"

namespace de {

class Dataset {
 public:
  Dataset(std::string name, std::filesystem::path path);

  const std::string& name() const { return name_; }
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t file_bytes() const { return file_bytes_; }
  // Whether the file on disk is still the one this object read (same size and time).
  bool is_current() const;

  // Throws DeeError (the file is bad) naming the file.
  const DeeReader& reader() const;
  const std::vector<ElementStats>& stats() const;
  // The file's problem, if opening it failed.
  std::optional<std::string> error() const;
  // What GET /datasets tells of it (opens the file, if not yet open).
  DatasetDescription description() const;

 private:
  std::string name_;
  std::filesystem::path path_;
  std::uint64_t file_bytes_ = 0;
  std::filesystem::file_time_type modified_;
  mutable std::once_flag open_once_, stats_once_;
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

  // Looks at the folder again: new files appear, removed ones go (stats of unchanged ones stay).
  void rescan();
  std::vector<std::shared_ptr<const Dataset>> list() const;
  // nullptr if there is no such data set.
  std::shared_ptr<const Dataset> find(const std::string& name) const;

 private:
  std::filesystem::path dir_;
  mutable std::mutex lock_;
  std::vector<std::shared_ptr<const Dataset>> sets_;  // sorted by name
};

}  // namespace de
