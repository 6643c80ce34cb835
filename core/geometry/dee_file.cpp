#include "core/geometry/dee_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/geometry/dee_format.h"
#include "core/geometry/octahedral.h"

namespace de {

namespace {

using namespace de::dee;

template <class T>
T get(const unsigned char* p, std::size_t offset) {
  T v;
  std::memcpy(&v, p + offset, sizeof v);
  return v;
}
template <class T>
void put(unsigned char* p, std::size_t offset, T v) {
  std::memcpy(p + offset, &v, sizeof v);
}

std::uint32_t crc(const void* data, std::size_t bytes) {
  return std::uint32_t(crc32_z(crc32_z(0, nullptr, 0), static_cast<const Bytef*>(data), bytes));
}

// RFC 3629 UTF-8: no overlongs, no surrogates, nothing above U+10FFFF.
bool valid_utf8(const std::string& s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = p[i];
    std::size_t len = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    }
    if ((c & 0xE0) == 0xC0) {
      len = 2;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4;
      cp = c & 0x07;
    } else return false;
    if (i + len > n) return false;
    for (std::size_t k = 1; k < len; ++k) {
      if ((p[i + k] & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (p[i + k] & 0x3F);
    }
    const std::uint32_t min_cp = len == 2 ? 0x80 : (len == 3 ? 0x800 : 0x10000);
    if (cp < min_cp || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += len;
  }
  return true;
}

std::string errno_text() { return std::strerror(errno); }

// Tangent-orthonormal frame of each sample from decoded q1: q1 is made exactly perpendicular to
// the tangent and q2 = t × q1 (the format's frame convention).
void complete_frames(Element& e) {
  for (std::size_t k = 0; k < e.samples.size(); ++k) {
    Sample& s = e.samples[k];
    const Vec3d t = sample_tangent(e, k);
    s.q1 = normalize(s.q1 - dot(s.q1, t) * t);
    s.q2 = cross(t, s.q1);
  }
}

// The sample block of an element, centres relative to `origin`. q1 is stored projected onto the
// plane ⊥ the tangent of the *stored* (float-rounded) centres, which is what a reader checks.
std::vector<unsigned char> encode_block(const Element& e, const Vec3d& origin) {
  const std::size_t n = e.samples.size();
  Element rounded;  // just the centres as the reader will see them, for the tangents
  rounded.samples.resize(n);
  std::vector<Vec3f> rel(n);
  for (std::size_t k = 0; k < n; ++k) {
    rel[k] = Vec3f(e.samples[k].c - origin);
    rounded.samples[k].c = origin + Vec3d(rel[k]);
  }
  bool centres_distinct = n >= 2;
  for (std::size_t k = 0; k + 1 < n; ++k)
    centres_distinct = centres_distinct && !(rounded.samples[k].c == rounded.samples[k + 1].c);
  std::vector<unsigned char> block(n * kSampleBytes);
  for (std::size_t k = 0; k < n; ++k) {
    const Sample& s = e.samples[k];
    Vec3d q1 = s.q1;
    if (centres_distinct) {
      const Vec3d t = sample_tangent(rounded, k);
      const Vec3d q = q1 - dot(q1, t) * t;
      if (length(q) > 0) q1 = normalize(q);
    }
    unsigned char* p = block.data() + k * kSampleBytes;
    put(p, sample::c + 0, rel[k].x);
    put(p, sample::c + 4, rel[k].y);
    put(p, sample::c + 8, rel[k].z);
    const Oct2 q = oct_encode(q1);
    put(p, sample::q1_oct + 0, q.u);
    put(p, sample::q1_oct + 4, q.v);
    put(p, sample::r1, float(s.r1));
    put(p, sample::r2, float(s.r2));
    put(p, sample::sigma, float(s.sigma));
  }
  return block;
}

DeeElementInfo info_of(const Element& e) {
  DeeElementInfo info;
  info.id = e.id;
  info.sample_count = std::uint32_t(e.samples.size());
  info.phi_min = e.phi_min;
  info.phi_max = e.phi_max;
  info.origin = e.samples.empty() ? Vec3d{} : e.samples.front().c;
  info.grid_points = e.grid_points;
  return info;
}

// Decodes a block without completing frames; returns "" or what is wrong.
std::string decode_block(const unsigned char* p, const DeeElementInfo& info, Element& e) {
  e.id = info.id;
  e.phi_min = info.phi_min;
  e.phi_max = info.phi_max;
  e.grid_points = info.grid_points;
  e.samples.resize(info.sample_count);
  for (std::size_t k = 0; k < info.sample_count; ++k, p += kSampleBytes) {
    Sample& s = e.samples[k];
    const Vec3d rel{get<float>(p, sample::c), get<float>(p, sample::c + 4), get<float>(p, sample::c + 8)};
    s.c = info.origin + rel;
    const Oct2 q{get<float>(p, sample::q1_oct), get<float>(p, sample::q1_oct + 4)};
    if (!(std::fabs(q.u) <= 1 && std::fabs(q.v) <= 1)) {  // also rejects NaN
      std::ostringstream m;
      m << "sample " << k << ": q1 octahedral code (" << q.u << ", " << q.v << ") is outside [-1, 1]²";
      return m.str();
    }
    s.q1 = oct_decode(q);
    s.q2 = {};
    s.r1 = get<float>(p, sample::r1);
    s.r2 = get<float>(p, sample::r2);
    s.sigma = get<float>(p, sample::sigma);
  }
  return check_element(e, AxisCheck::q1_only);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reader

DeeReader::DeeReader(std::string path, std::string label)
    : path_(std::move(path)), label_(label.empty() ? path_ : std::move(label)) {
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw DeeError(label_ + ": cannot open: " + errno_text());
  try {
    read_header_and_index();
  } catch (...) {
    ::close(fd_);  // no destructor runs for a constructor that throws
    fd_ = -1;
    throw;
  }
}

void DeeReader::read_header_and_index() {
  struct stat st {};
  if (::fstat(fd_, &st) != 0) fail("cannot stat: " + errno_text());
  if (!S_ISREG(st.st_mode)) fail("not a regular file");
  file_size_ = std::uint64_t(st.st_size);

  // Header.
  if (file_size_ < kHeaderBytes) {
    fail("truncated: " + std::to_string(file_size_) + " bytes, shorter than the " + std::to_string(kHeaderBytes) +
         "-byte header");
  }
  unsigned char h[kHeaderBytes];
  read_exact(0, h, kHeaderBytes, "header");
  if (std::memcmp(h + header::magic, kMagic.data(), kMagic.size()) != 0) fail("not a .dee file (wrong magic bytes)");
  if (const auto v = get<std::uint32_t>(h, header::version); v != kVersion)
    fail("unsupported version " + std::to_string(v) + " (this reader knows " + std::to_string(kVersion) + ")");
  if (const auto hb = get<std::uint32_t>(h, header::header_bytes); hb != kHeaderBytes)
    fail("header: header_bytes is " + std::to_string(hb) + ", expected " + std::to_string(kHeaderBytes));
  if (crc(h, header::header_crc) != get<std::uint32_t>(h, header::header_crc)) fail("header: checksum mismatch (header damaged)");

  const auto element_count = get<std::uint64_t>(h, header::element_count);
  sample_count_ = get<std::uint64_t>(h, header::sample_count);
  const auto index_offset = get<std::uint64_t>(h, header::index_offset);
  cell_size_ = get<double>(h, header::cell_size);
  const auto metadata_bytes = get<std::uint32_t>(h, header::metadata_bytes);
  if (!(std::isfinite(cell_size_) && cell_size_ > 0))
    fail("header: cell_size " + std::to_string(cell_size_) + " is not a finite positive number");

  // Counts the file can hold (each bound checked before it is multiplied, so nothing overflows).
  if (metadata_bytes > kMaxMetadataBytes)
    fail("header: metadata_bytes " + std::to_string(metadata_bytes) + " exceeds the 1 MiB limit");
  const std::uint64_t body = file_size_ - kHeaderBytes;
  if (element_count > body / kIndexEntryBytes)
    fail("header: element_count " + std::to_string(element_count) + " cannot fit in a " + std::to_string(file_size_) +
         "-byte file (truncated?)");
  if (sample_count_ > body / kSampleBytes)
    fail("header: sample_count " + std::to_string(sample_count_) + " cannot fit in a " + std::to_string(file_size_) +
         "-byte file (truncated?)");
  const std::uint64_t index_bytes = element_count * kIndexEntryBytes;
  const std::uint64_t data_begin = kHeaderBytes + metadata_bytes;
  if (data_begin + sample_count_ * kSampleBytes + index_bytes > file_size_)
    fail("truncated: header promises " + std::to_string(element_count) + " elements and " + std::to_string(sample_count_) +
         " samples, the file has only " + std::to_string(file_size_) + " bytes");
  if (index_offset < data_begin || index_offset > file_size_ || file_size_ - index_offset != index_bytes)
    fail("header: the element index (offset " + std::to_string(index_offset) + ", " + std::to_string(index_bytes) +
         " bytes) does not end at the end of the file (" + std::to_string(file_size_) + " bytes): truncated or padded");

  // Metadata.
  metadata_.resize(metadata_bytes);
  read_exact(kHeaderBytes, metadata_.data(), metadata_bytes, "metadata");
  if (crc(metadata_.data(), metadata_bytes) != get<std::uint32_t>(h, header::metadata_crc)) fail("metadata: checksum mismatch");
  if (!valid_utf8(metadata_)) fail("metadata: not valid UTF-8");

  // Element index.
  std::vector<unsigned char> raw(index_bytes);
  read_exact(index_offset, raw.data(), raw.size(), "element index");
  if (crc(raw.data(), raw.size()) != get<std::uint32_t>(h, header::index_crc)) fail("element index: checksum mismatch");
  index_.resize(element_count);
  std::uint64_t samples_seen = 0;
  for (std::size_t i = 0; i < element_count; ++i) {
    const unsigned char* p = raw.data() + i * kIndexEntryBytes;
    DeeElementInfo& e = index_[i];
    e.id = get<std::uint64_t>(p, entry::id);
    e.block_offset = get<std::uint64_t>(p, entry::block_offset);
    e.sample_count = get<std::uint32_t>(p, entry::sample_count);
    e.block_crc = get<std::uint32_t>(p, entry::block_crc);
    e.phi_min = get<double>(p, entry::phi_min);
    e.phi_max = get<double>(p, entry::phi_max);
    e.origin = {get<double>(p, entry::origin), get<double>(p, entry::origin + 8), get<double>(p, entry::origin + 16)};
    e.grid_points = get<std::uint64_t>(p, entry::grid_points);
    if (i > 0 && e.id <= index_[i - 1].id) {
      fail_element(i, e.id == index_[i - 1].id
                          ? "duplicate element id"
                          : "index not sorted by increasing id (previous id " + std::to_string(index_[i - 1].id) + ")");
    }
    if (e.sample_count < kMinSamplesPerElement)
      fail_element(i, "sample_count " + std::to_string(e.sample_count) + " is below the minimum of " +
                          std::to_string(kMinSamplesPerElement));
    const std::uint64_t block_bytes = std::uint64_t(e.sample_count) * kSampleBytes;
    if (e.block_offset < data_begin || e.block_offset > index_offset || index_offset - e.block_offset < block_bytes)
      fail_element(i, "sample block (offset " + std::to_string(e.block_offset) + ", " + std::to_string(block_bytes) +
                          " bytes) lies outside the data area");
    if (!isfinite(e.origin)) fail_element(i, "origin is not finite");
    if (!std::isfinite(e.phi_min) || !std::isfinite(e.phi_max)) fail_element(i, "phi_min/phi_max not finite");
    if (e.phi_min > e.phi_max) fail_element(i, "phi_min > phi_max");
    samples_seen += e.sample_count;  // ≤ 2^32 × element_count: no overflow
  }
  if (samples_seen != sample_count_)
    fail("element index: blocks hold " + std::to_string(samples_seen) + " samples, the header says " +
         std::to_string(sample_count_));
  std::vector<std::size_t> by_offset(element_count);
  for (std::size_t i = 0; i < element_count; ++i) by_offset[i] = i;
  std::sort(by_offset.begin(), by_offset.end(),
            [&](std::size_t a, std::size_t b) { return index_[a].block_offset < index_[b].block_offset; });
  for (std::size_t k = 1; k < by_offset.size(); ++k) {
    const DeeElementInfo& prev = index_[by_offset[k - 1]];
    if (prev.block_offset + std::uint64_t(prev.sample_count) * kSampleBytes > index_[by_offset[k]].block_offset)
      fail_element(by_offset[k], "sample block overlaps the block of element id " + std::to_string(prev.id));
  }
}

DeeReader::~DeeReader() {
  if (fd_ >= 0) ::close(fd_);
}

void DeeReader::fail(const std::string& what) const { throw DeeError(label_ + ": " + what); }

void DeeReader::fail_element(std::size_t position, const std::string& what) const {
  fail("element #" + std::to_string(position) + " (id " + std::to_string(index_[position].id) + "): " + what);
}

void DeeReader::read_exact(std::uint64_t offset, void* dst, std::size_t bytes, const char* what) const {
  auto* p = static_cast<unsigned char*>(dst);
  while (bytes > 0) {
    const ssize_t got = ::pread(fd_, p, bytes, off_t(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) fail(std::string("reading the ") + what + ": " + errno_text());
    if (got == 0) fail(std::string("truncated while reading the ") + what);
    p += got;
    offset += std::uint64_t(got);
    bytes -= std::size_t(got);
  }
}

std::optional<std::size_t> DeeReader::find(std::uint64_t id) const {
  const auto it =
      std::lower_bound(index_.begin(), index_.end(), id, [](const DeeElementInfo& e, std::uint64_t v) { return e.id < v; });
  if (it == index_.end() || it->id != id) return std::nullopt;
  return std::size_t(it - index_.begin());
}

Element DeeReader::load(std::size_t position) const {
  if (position >= index_.size())
    fail("no element at position " + std::to_string(position) + " (" + std::to_string(index_.size()) + " elements)");
  const DeeElementInfo& info = index_[position];
  std::vector<unsigned char> block(std::size_t(info.sample_count) * kSampleBytes);
  read_exact(info.block_offset, block.data(), block.size(), "sample block");
  if (crc(block.data(), block.size()) != info.block_crc) fail_element(position, "sample block checksum mismatch");
  Element e;
  if (const std::string bad = decode_block(block.data(), info, e); !bad.empty()) fail_element(position, bad);
  complete_frames(e);
  return e;
}

DataSet DeeReader::load_all() const {
  DataSet d;
  d.cell_size = cell_size_;
  d.metadata = metadata_;
  d.elements.reserve(index_.size());
  for (std::size_t i = 0; i < index_.size(); ++i) d.elements.push_back(load(i));
  return d;
}

// ---------------------------------------------------------------------------------------------
// Writer

DeeWriter::DeeWriter(std::string path, double cell_size, std::string metadata)
    : path_(std::move(path)), cell_size_(cell_size), metadata_(std::move(metadata)) {
  if (!(std::isfinite(cell_size_) && cell_size_ > 0))
    throw DeeError(path_ + ": cell_size " + std::to_string(cell_size_) + " is not a finite positive number");
  if (metadata_.size() > kMaxMetadataBytes) throw DeeError(path_ + ": metadata exceeds the 1 MiB limit");
  if (!valid_utf8(metadata_)) throw DeeError(path_ + ": metadata is not valid UTF-8");
  try {
    file_ = std::make_unique<AtomicFile>(path_);
  } catch (const FileError& e) {
    throw DeeError(e.what());
  }
  unsigned char placeholder[kHeaderBytes] = {};
  append(placeholder, sizeof placeholder);
  append(metadata_.data(), metadata_.size());
}

DeeWriter::~DeeWriter() = default;

void DeeWriter::append(const void* src, std::size_t bytes) {
  try {
    file_->append(src, bytes);
  } catch (const FileError& e) {
    file_.reset();
    throw DeeError(e.what());
  }
}

void DeeWriter::add(const Element& e) {
  if (!file_) throw DeeError(path_ + ": writer already finished or failed");
  const std::string elem = "element id " + std::to_string(e.id) + ": ";
  if (ids_.count(e.id)) throw DeeError(path_ + ": " + elem + "duplicate element id");
  if (e.samples.size() > UINT32_MAX) throw DeeError(path_ + ": " + elem + "too many samples");
  if (std::string bad = check_element(e, AxisCheck::q1_and_q2); !bad.empty()) throw DeeError(path_ + ": " + elem + bad);
  // What a reader will see must pass the reader's checks too (float rounding can merge centres).
  DeeElementInfo info = info_of(e);
  info.block_offset = file_->size();
  const std::vector<unsigned char> block = encode_block(e, info.origin);
  Element stored;
  if (std::string bad = decode_block(block.data(), info, stored); !bad.empty())
    throw DeeError(path_ + ": " + elem + "after rounding to the file's precision, " + bad);
  info.block_crc = crc(block.data(), block.size());
  append(block.data(), block.size());
  ids_.insert(e.id);
  index_.push_back(info);
  sample_count_ += info.sample_count;
}

void DeeWriter::finish() {
  if (!file_) throw DeeError(path_ + ": writer already finished or failed");
  std::sort(index_.begin(), index_.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  const std::uint64_t index_offset = file_->size();
  std::vector<unsigned char> raw(index_.size() * kIndexEntryBytes);
  for (std::size_t i = 0; i < index_.size(); ++i) {
    unsigned char* p = raw.data() + i * kIndexEntryBytes;
    const DeeElementInfo& e = index_[i];
    put(p, entry::id, e.id);
    put(p, entry::block_offset, e.block_offset);
    put(p, entry::sample_count, e.sample_count);
    put(p, entry::block_crc, e.block_crc);
    put(p, entry::phi_min, e.phi_min);
    put(p, entry::phi_max, e.phi_max);
    put(p, entry::origin, e.origin.x);
    put(p, entry::origin + 8, e.origin.y);
    put(p, entry::origin + 16, e.origin.z);
    put(p, entry::grid_points, e.grid_points);
  }
  append(raw.data(), raw.size());

  unsigned char h[kHeaderBytes] = {};
  std::memcpy(h + header::magic, kMagic.data(), kMagic.size());
  put(h, header::version, kVersion);
  put(h, header::header_bytes, std::uint32_t(kHeaderBytes));
  put(h, header::element_count, std::uint64_t(index_.size()));
  put(h, header::sample_count, sample_count_);
  put(h, header::index_offset, index_offset);
  put(h, header::cell_size, cell_size_);
  put(h, header::metadata_bytes, std::uint32_t(metadata_.size()));
  put(h, header::metadata_crc, crc(metadata_.data(), metadata_.size()));
  put(h, header::index_crc, crc(raw.data(), raw.size()));
  put(h, header::header_crc, crc(h, header::header_crc));
  try {
    file_->overwrite(0, h, kHeaderBytes);
    file_->commit();
  } catch (const FileError& e) {
    file_.reset();
    throw DeeError(e.what());
  }
  file_.reset();
}

// ---------------------------------------------------------------------------------------------

Element dee_round_trip(const Element& e) {
  const DeeElementInfo info = info_of(e);
  Element r;
  if (decode_block(encode_block(e, info.origin).data(), info, r).empty()) complete_frames(r);
  return r;
}

void write_dee(const std::string& path, const DataSet& data) {
  DeeWriter w(path, data.cell_size, data.metadata);
  for (const Element& e : data.elements) w.add(e);
  w.finish();
}

DataSet read_dee(const std::string& path) { return DeeReader(path).load_all(); }

}  // namespace de
