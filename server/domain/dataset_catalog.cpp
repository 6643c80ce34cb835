#include "server/domain/dataset_catalog.h"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace de {

namespace fs = std::filesystem;

std::optional<FileIdentity> identity_of(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  return FileIdentity{std::uint64_t(st.st_dev), std::uint64_t(st.st_ino), std::uint64_t(st.st_size),
                      std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

namespace {

std::atomic<std::uint64_t> next_version{1};

}  // namespace

Dataset::Dataset(std::string name, fs::path path, std::string label)
    : name_(std::move(name)), path_(std::move(path)), label_(std::move(label)), version_(next_version++) {
  identity_ = identity_of(path_).value_or(FileIdentity{});
}

bool Dataset::is_current() const { return identity_of(path_) == identity_; }

const DeeReader& Dataset::reader() const {
  std::call_once(open_once_, [&] {
    try {
      reader_ = std::make_unique<DeeReader>(path_.string(), label_);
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
  d.file_bytes = identity_.bytes;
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

const CentreLines& Dataset::centre_lines() const {
  const DeeReader& r = reader();
  std::call_once(lines_once_, [&] {
    CentreLines out;
    out.start.reserve(r.index().size() + 1);
    out.points.reserve(r.sample_count());
    for (std::size_t i = 0; i < r.index().size(); ++i) {
      out.start.push_back(out.points.size());
      for (const Sample& s : r.load(i).samples) out.points.push_back(s.c);
    }
    out.start.push_back(out.points.size());
    lines_ = std::move(out);
  });
  return lines_;
}

std::optional<AxisBox> Dataset::centre_bounds() const {
  const CentreLines& lines = centre_lines();
  if (lines.points.empty()) return std::nullopt;
  AxisBox b{lines.points[0], lines.points[0]};
  for (const Vec3d& p : lines.points) {
    b.lo = vmin(b.lo, p);
    b.hi = vmax(b.hi, p);
  }
  return b;
}

bool is_dataset_name(const std::string& name) {
  if (name.empty() || name.size() > 200 || name[0] == '.') return false;
  return std::all_of(name.begin(), name.end(),
                     [](unsigned char c) { return std::isalnum(c) || c == '.' || c == '_' || c == '-'; });
}

DatasetCatalog::DatasetCatalog(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) throw std::runtime_error("--data: '" + dir_.string() + "' is not a folder");
  canonical_dir_ = fs::canonical(dir_, ec);
  if (ec) throw std::runtime_error("--data: '" + dir_.string() + "': " + ec.message());
  rescan();
}

bool DatasetCatalog::may_serve(const fs::directory_entry& entry) const {
  std::error_code ec;
  const fs::file_status own = entry.symlink_status(ec);
  if (ec) return false;
  if (fs::is_regular_file(own)) return true;
  if (!fs::is_symlink(own)) return false;
  // A link is followed only to a regular file in the folder or below it.
  const fs::path target = fs::canonical(entry.path(), ec);
  if (ec || !fs::is_regular_file(target, ec)) return false;
  const auto [dir_end, unused] = std::mismatch(canonical_dir_.begin(), canonical_dir_.end(), target.begin(), target.end());
  return dir_end == canonical_dir_.end();
}

void DatasetCatalog::rescan() {
  std::vector<std::shared_ptr<const Dataset>> found;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec)) {
    if (entry.path().extension() != ".dee") continue;
    const std::string name = entry.path().stem().string();
    if (!may_serve(entry)) {
      report_skipped(entry.path().filename().string(), "not a regular file in the data folder (nor a link to one)");
      continue;
    }
    if (!is_dataset_name(name)) {
      report_skipped(entry.path().filename().string(),
                     "a data set's name is up to 200 letters, digits, '.', '_' and '-', not starting with '.'");
      continue;
    }
    found.push_back(nullptr);
    // Keep the object (and what it has loaded) of a file that is still there, unchanged.
    if (auto old = find_listed(name); old && old->is_current()) found.back() = old;
    else found.back() = std::make_shared<const Dataset>(name, entry.path(), entry.path().filename().string());
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a->name() < b->name(); });
  std::lock_guard<std::mutex> g(lock_);
  sets_ = std::move(found);
}

void DatasetCatalog::report_skipped(const std::string& file, const std::string& why) {
  {
    std::lock_guard<std::mutex> g(lock_);
    if (!reported_.insert(file).second) return;  // once a file, not at every look
  }
  std::string shown;  // the name as it is, but for bytes a terminal would act on
  for (const unsigned char c : file.substr(0, 300)) shown += c < 0x20 || c == 0x7f ? '?' : char(c);
  std::fprintf(stderr, "de-server: data folder: not serving '%s': %s\n", shown.c_str(), why.c_str());
}

std::vector<std::shared_ptr<const Dataset>> DatasetCatalog::list() const {
  std::lock_guard<std::mutex> g(lock_);
  return sets_;
}

std::shared_ptr<const Dataset> DatasetCatalog::find_listed(const std::string& name) const {
  if (!is_dataset_name(name)) return nullptr;
  std::lock_guard<std::mutex> g(lock_);
  const auto it =
      std::lower_bound(sets_.begin(), sets_.end(), name, [](const auto& d, const std::string& n) { return d->name() < n; });
  return it != sets_.end() && (*it)->name() == name ? *it : nullptr;
}

std::shared_ptr<const Dataset> DatasetCatalog::find(const std::string& name) {
  auto d = find_listed(name);
  if (d && d->is_current()) return d;
  rescan();  // new, replaced, rewritten or removed since the last look
  return find_listed(name);
}

}  // namespace de
