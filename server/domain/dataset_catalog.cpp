#include "server/domain/dataset_catalog.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace de {

namespace fs = std::filesystem;

Dataset::Dataset(std::string name, fs::path path) : name_(std::move(name)), path_(std::move(path)) {
  std::error_code ec;
  file_bytes_ = fs::file_size(path_, ec);
  if (ec) file_bytes_ = 0;
  modified_ = fs::last_write_time(path_, ec);
}

bool Dataset::is_current() const {
  std::error_code ec1, ec2;
  const auto bytes = fs::file_size(path_, ec1);
  const auto modified = fs::last_write_time(path_, ec2);
  return !ec1 && !ec2 && bytes == file_bytes_ && modified == modified_;
}

const DeeReader& Dataset::reader() const {
  std::call_once(open_once_, [&] {
    try {
      reader_ = std::make_unique<DeeReader>(path_.string());
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  });
  if (!reader_) throw DeeError(*error_);
  return *reader_;
}

std::optional<std::string> Dataset::error() const {
  try {
    reader();
  } catch (const DeeError&) {
  }
  return error_;
}

DatasetDescription Dataset::description() const {
  DatasetDescription d;
  d.name = name_;
  d.file_bytes = file_bytes_;
  d.error = error();
  if (d.error) return d;
  d.elements = reader_->index().size();
  d.samples = reader_->sample_count();
  d.cell_size = reader_->cell_size();
  return d;
}

const std::vector<ElementStats>& Dataset::stats() const {
  const DeeReader& r = reader();
  std::call_once(stats_once_, [&] {
    // One pass over the file: each element is decoded, measured and dropped.
    std::vector<ElementStats> out;
    out.reserve(r.index().size());
    for (std::size_t i = 0; i < r.index().size(); ++i) {
      out.push_back(element_stats(r.load(i)));
    }
    stats_ = std::move(out);
  });
  return stats_;
}

bool is_dataset_name(const std::string& name) {
  if (name.empty() || name.size() > 200 || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '.' || c == '_' || c == '-';
  });
}

DatasetCatalog::DatasetCatalog(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) throw std::runtime_error("--data: '" + dir_.string() + "' is not a folder");
  rescan();
}

void DatasetCatalog::rescan() {
  std::vector<std::shared_ptr<const Dataset>> found;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec)) {
    if (!entry.is_regular_file(ec) || entry.path().extension() != ".dee") continue;
    const std::string name = entry.path().stem().string();
    if (!is_dataset_name(name)) continue;
    found.push_back(nullptr);
    // Keep the object (and what it has loaded) of a file that is still there.
    if (auto old = find(name); old && old->is_current()) found.back() = old;
    else found.back() = std::make_shared<const Dataset>(name, entry.path());
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a->name() < b->name(); });
  std::lock_guard<std::mutex> g(lock_);
  sets_ = std::move(found);
}

std::vector<std::shared_ptr<const Dataset>> DatasetCatalog::list() const {
  std::lock_guard<std::mutex> g(lock_);
  return sets_;
}

std::shared_ptr<const Dataset> DatasetCatalog::find(const std::string& name) const {
  if (!is_dataset_name(name)) return nullptr;
  std::lock_guard<std::mutex> g(lock_);
  const auto it = std::lower_bound(sets_.begin(), sets_.end(), name, [](const auto& d, const std::string& n) { return d->name() < n; });
  return it != sets_.end() && (*it)->name() == name ? *it : nullptr;
}

}  // namespace de
