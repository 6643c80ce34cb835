// The .dee reader and writer: round trips, lazy loading of single elements, and rejection of
// every damaged file (truncations, random corruptions with and without repaired checksums,
// each invalid field) with a message naming what is wrong; atomic writes.
#include "core/geometry/dee_file.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include "core/demo/demo_scenes.h"
#include "core/geometry/dee_format.h"
#include "tests/unit/support/temp_dir.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<unsigned char>;

Bytes read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}
void write_bytes(const std::string& path, const Bytes& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}
template <class T>
T field(const Bytes& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}
template <class T>
void set_field(Bytes& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof v);
}
std::uint32_t crc_of(const unsigned char* p, std::size_t n) { return std::uint32_t(crc32_z(0, p, n)); }

// Recomputes every checksum a damaged file carries, so that the reader's field checks (not just
// its checksums) are what rejects it. Offsets that point outside the file are left alone.
void refresh_checksums(Bytes& b) {
  using namespace dee;
  if (b.size() < kHeaderBytes) return;
  const auto meta = field<std::uint32_t>(b, header::metadata_bytes);
  if (kHeaderBytes + std::uint64_t(meta) <= b.size()) set_field(b, header::metadata_crc, crc_of(b.data() + kHeaderBytes, meta));
  const auto count = field<std::uint64_t>(b, header::element_count);
  const auto index = field<std::uint64_t>(b, header::index_offset);
  if (count < b.size() && index <= b.size() && (b.size() - index) / kIndexEntryBytes >= count) {
    for (std::uint64_t i = 0; i < count; ++i) {
      const std::size_t e = std::size_t(index + i * kIndexEntryBytes);
      const auto off = field<std::uint64_t>(b, e + entry::block_offset);
      const auto n = std::uint64_t(field<std::uint32_t>(b, e + entry::sample_count)) * kSampleBytes;
      if (off <= b.size() && n <= b.size() - off) set_field(b, e + entry::block_crc, crc_of(b.data() + off, n));
    }
    set_field(b, header::index_crc, crc_of(b.data() + index, std::size_t(count * kIndexEntryBytes)));
  }
  set_field(b, header::header_crc, crc_of(b.data(), header::header_crc));
}

// Expects the reader to reject the file (opening or loading every element) with a message that
// contains `needle`.
void expect_rejected(const std::string& path, const std::string& needle) {
  try {
    DeeReader r(path);
    r.load_all();
    ADD_FAILURE() << "accepted a file that should be rejected for: " << needle;
  } catch (const DeeError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "message: " << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << "message does not name the file: " << e.what();
  }
}

DataSet sample_data() {
  DataSet d = random_population(6, 42);
  d.cell_size = 0.25;
  d.metadata = R"({"source": "unit test", "delta_e": 5})";
  d.elements.push_back(helix(2000, 12, 10, 2, 2.5, 1.0, 2, 21));  // ids sorted: 1000..1005, 2000
  d.elements.back().samples.front().r1 = 0;                       // zero radius at an extremum is allowed
  return d;
}

void expect_same(const Element& a, const Element& b, double tol) {
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.phi_min, b.phi_min);
  EXPECT_EQ(a.phi_max, b.phi_max);
  EXPECT_EQ(a.grid_points, b.grid_points);
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    const Sample &s = a.samples[k], &t = b.samples[k];
    EXPECT_LE(length(s.c - t.c), tol * (1 + length(s.c)));
    EXPECT_LE(length(s.q1 - t.q1), tol);
    EXPECT_LE(length(s.q2 - t.q2), tol);
    EXPECT_NEAR(s.r1, t.r1, tol * (1 + s.r1));
    EXPECT_NEAR(s.r2, t.r2, tol * (1 + s.r2));
    EXPECT_NEAR(s.sigma, t.sigma, tol);
  }
}

TEST(DeeFile, RoundTripKeepsEverySampleToFloatPrecision) {
  TempDir dir;
  const DataSet d = sample_data();
  write_dee(dir.file("a.dee"), d);
  const DataSet back = read_dee(dir.file("a.dee"));
  EXPECT_EQ(back.cell_size, d.cell_size);
  EXPECT_EQ(back.metadata, d.metadata);
  ASSERT_EQ(back.elements.size(), d.elements.size());
  for (std::size_t i = 0; i < d.elements.size(); ++i) {
    expect_same(d.elements[i], back.elements[i], 1e-6);
    expect_same(dee_round_trip(d.elements[i]), back.elements[i], 1e-12);  // exactly what was stored
  }
}

TEST(DeeFile, SampleIsThirtyTwoBytes) {
  TempDir dir;
  const DataSet d = sample_data();
  write_dee(dir.file("a.dee"), d);
  std::size_t samples = 0;
  for (const Element& e : d.elements) samples += e.samples.size();
  const std::size_t expected = dee::kHeaderBytes + d.metadata.size() + 32 * samples + 72 * d.elements.size();
  EXPECT_EQ(fs::file_size(dir.file("a.dee")), expected);
}

TEST(DeeFile, FarFromOriginKeepsFullPrecision) {
  TempDir dir;
  DataSet d;
  d.elements.push_back(helix(1, 12, 10, 2, 2.5, 1.0, 2, 21));
  for (Sample& s : d.elements[0].samples) s.c += Vec3d{1e5, -2e5, 3e5};
  write_dee(dir.file("far.dee"), d);
  const DataSet back = read_dee(dir.file("far.dee"));
  for (std::size_t k = 0; k < d.elements[0].samples.size(); ++k)
    EXPECT_LT(length(back.elements[0].samples[k].c - d.elements[0].samples[k].c), 1e-5);  // float at 1e5 would be 8e-3
}

TEST(DeeFile, LoadsOneElementByIdWithoutTheOthers) {
  TempDir dir;
  const DataSet d = sample_data();
  write_dee(dir.file("a.dee"), d);
  // Damage another element's block: loading the wanted one must still work.
  Bytes b = read_bytes(dir.file("a.dee"));
  DeeReader probe(dir.file("a.dee"));
  const auto other = probe.index()[0];
  b[other.block_offset + 3] ^= 0xFF;
  write_bytes(dir.file("b.dee"), b);
  DeeReader r(dir.file("b.dee"));
  const auto pos = r.find(2000);
  ASSERT_TRUE(pos.has_value());
  expect_same(d.elements.back(), r.load(*pos), 1e-6);
  EXPECT_FALSE(r.find(123456).has_value());
  EXPECT_THROW(r.load(0), DeeError);
}

TEST(DeeFile, FrameIsRightHandedWithDerivedQ2) {
  TempDir dir;
  write_dee(dir.file("a.dee"), sample_data());
  for (const Element& e : read_dee(dir.file("a.dee")).elements) {
    for (std::size_t k = 0; k < e.samples.size(); ++k) {
      const Vec3d t = sample_tangent(e, k);
      EXPECT_NEAR(dot(e.samples[k].q1, t), 0, 1e-12);
      EXPECT_LT(length(e.samples[k].q2 - cross(t, e.samples[k].q1)), 1e-12);
    }
  }
}

TEST(DeeFile, EmptyDataSetIsValid) {
  TempDir dir;
  write_dee(dir.file("empty.dee"), DataSet{});
  DeeReader r(dir.file("empty.dee"));
  EXPECT_TRUE(r.index().empty());
}

TEST(DeeFile, RejectsEveryTruncation) {
  TempDir dir;
  DataSet d = random_population(2, 3);
  write_dee(dir.file("a.dee"), d);
  const Bytes full = read_bytes(dir.file("a.dee"));
  for (std::size_t n = 0; n < full.size(); ++n) {
    write_bytes(dir.file("t.dee"), Bytes(full.begin(), full.begin() + std::ptrdiff_t(n)));
    EXPECT_THROW(DeeReader(dir.file("t.dee")).load_all(), DeeError) << "truncated to " << n << " bytes";
  }
  Bytes padded = full;
  padded.push_back(0);
  write_bytes(dir.file("p.dee"), padded);
  expect_rejected(dir.file("p.dee"), "does not end at the end of the file");
}

TEST(DeeFile, RandomCorruptionsNeverCrashAndAreCaught) {
  TempDir dir;
  write_dee(dir.file("a.dee"), sample_data());
  const Bytes clean = read_bytes(dir.file("a.dee"));
  std::mt19937_64 rng(test_seed());
  std::uniform_int_distribution<std::size_t> pos(0, clean.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255), count(1, 8);
  int rejected = 0, accepted = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    Bytes b = clean;
    for (int k = count(rng); k > 0; --k) b[pos(rng)] = (unsigned char)byte(rng);
    // Half the trials repair the checksums, so the field checks must do the work.
    const bool repaired = trial % 2 == 1;
    if (repaired) refresh_checksums(b);
    if (b == clean) continue;
    write_bytes(dir.file("c.dee"), b);
    try {
      DeeReader r(dir.file("c.dee"));
      const DataSet d = r.load_all();
      // Accepted only if the checksums were repaired and every element is still valid.
      ASSERT_TRUE(repaired) << "a checksum missed a corruption";
      for (const Element& e : d.elements) ASSERT_EQ(check_element(e, AxisCheck::q1_only), "");
      ++accepted;
    } catch (const DeeError& e) {
      ASSERT_GT(std::strlen(e.what()), dir.file("c.dee").size() + 5) << "uninformative message";
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 3000);
  RecordProperty("accepted_after_checksum_repair", accepted);
}

// Writes the sample data, applies `damage` to the bytes, repairs checksums, and expects a
// rejection whose message contains `needle`.
void expect_damage_rejected(const std::function<void(Bytes&, const DeeReader&)>& damage, const std::string& needle,
                            bool repair = true) {
  TempDir dir;
  write_dee(dir.file("a.dee"), sample_data());
  Bytes b = read_bytes(dir.file("a.dee"));
  {
    DeeReader r(dir.file("a.dee"));
    damage(b, r);
  }
  if (repair) refresh_checksums(b);
  write_bytes(dir.file("bad.dee"), b);
  expect_rejected(dir.file("bad.dee"), needle);
}

std::size_t sample_at(const DeeReader& r, std::size_t element, std::size_t k) {
  return std::size_t(r.index()[element].block_offset + k * dee::kSampleBytes);
}
std::size_t entry_at(const Bytes& b, std::size_t element) {
  return std::size_t(field<std::uint64_t>(b, dee::header::index_offset) + element * dee::kIndexEntryBytes);
}

TEST(DeeFile, RejectsEachInvalidFieldByName) {
  using namespace dee;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  expect_damage_rejected([](Bytes& b, const DeeReader&) { b[0] = 'X'; }, "wrong magic");
  expect_damage_rejected([](Bytes& b, const DeeReader&) { set_field<std::uint32_t>(b, header::version, 9); },
                         "unsupported version 9");
  expect_damage_rejected([](Bytes& b, const DeeReader&) { b[header::element_count] ^= 1; }, "checksum mismatch", false);
  expect_damage_rejected([](Bytes& b, const DeeReader&) { set_field<double>(b, header::cell_size, -1.0); }, "cell_size");
  expect_damage_rejected([](Bytes& b, const DeeReader&) { set_field<std::uint64_t>(b, header::element_count, ~0ull); },
                         "element_count");
  expect_damage_rejected([](Bytes& b, const DeeReader&) { set_field<std::uint64_t>(b, header::sample_count, 1ull << 40); },
                         "sample_count");
  expect_damage_rejected([](Bytes& b, const DeeReader&) { b[dee::kHeaderBytes + 1] = 0xFF; }, "not valid UTF-8");
  expect_damage_rejected([&](Bytes& b, const DeeReader& r) { set_field(b, sample_at(r, 2, 3) + sample::r1, -0.5f); },
                         "element #2 (id 1002): sample 3: r1 is negative");
  expect_damage_rejected([&](Bytes& b, const DeeReader& r) { set_field(b, sample_at(r, 1, 0) + sample::r2, nan); },
                         "element #1 (id 1001): sample 0: a field is NaN");
  expect_damage_rejected(
      [&](Bytes& b, const DeeReader& r) { set_field(b, sample_at(r, 0, 1) + sample::c, std::numeric_limits<float>::infinity()); },
      "sample 1: a field is NaN or infinite");
  expect_damage_rejected([&](Bytes& b, const DeeReader& r) { set_field(b, sample_at(r, 0, 2) + sample::q1_oct, 3.0f); },
                         "sample 2: q1 octahedral code");
  expect_damage_rejected(
      [&](Bytes& b, const DeeReader& r) {
        // q1 along the tangent: decode, and store the tangent instead.
        const Element e = r.load(0);
        const Vec3d t = sample_tangent(e, 1);
        const double l1 = std::fabs(t.x) + std::fabs(t.y) + std::fabs(t.z);
        Vec3d p = t / l1;
        if (p.z < 0) p = {(1 - std::fabs(p.y)) * (p.x >= 0 ? 1 : -1), (1 - std::fabs(p.x)) * (p.y >= 0 ? 1 : -1), 0};
        set_field(b, sample_at(r, 0, 1) + sample::q1_oct, float(p.x));
        set_field(b, sample_at(r, 0, 1) + sample::q1_oct + 4, float(p.y));
      },
      "sample 1: q1 is not perpendicular to the tangent");
  expect_damage_rejected([&](Bytes& b, const DeeReader& r) { set_field(b, sample_at(r, 0, 4) + sample::sigma, 0.01f); },
                         "sample 4: sigma");
  expect_damage_rejected([&](Bytes& b, const DeeReader& r) { set_field(b, sample_at(r, 0, 4) + sample::sigma, 1.5f); },
                         "outside [0, 1]");
  expect_damage_rejected(
      [&](Bytes& b, const DeeReader& r) {
        std::memcpy(b.data() + sample_at(r, 0, 3) + sample::c, b.data() + sample_at(r, 0, 2) + sample::c, 12);
      },
      "sample 2: centre equals the next sample's centre");
  expect_damage_rejected(
      [&](Bytes& b, const DeeReader&) {
        set_field(b, entry_at(b, 1) + entry::id, field<std::uint64_t>(b, entry_at(b, 0) + entry::id));
      },
      "element #1 (id 1000): duplicate element id");
  expect_damage_rejected([&](Bytes& b, const DeeReader&) { set_field<std::uint64_t>(b, entry_at(b, 2) + entry::id, 5); },
                         "not sorted by increasing id");
  expect_damage_rejected(
      [&](Bytes& b, const DeeReader&) {
        set_field(b, entry_at(b, 1) + entry::block_offset, field<std::uint64_t>(b, entry_at(b, 0) + entry::block_offset) + 32);
      },
      "overlaps");
  expect_damage_rejected(
      [&](Bytes& b, const DeeReader&) { set_field<std::uint64_t>(b, entry_at(b, 0) + entry::block_offset, 1ull << 50); },
      "outside the data area");
  expect_damage_rejected(
      [&](Bytes& b, const DeeReader&) { set_field<std::uint32_t>(b, entry_at(b, 0) + entry::sample_count, 1); },
      "below the minimum");
  expect_damage_rejected([&](Bytes& b, const DeeReader&) { set_field(b, entry_at(b, 0) + entry::phi_min, 10.0); },
                         "phi_min > phi_max");
  expect_damage_rejected(
      [&](Bytes& b, const DeeReader&) {
        set_field(b, entry_at(b, 0) + entry::origin + 8, std::numeric_limits<double>::quiet_NaN());
      },
      "origin is not finite");
  expect_damage_rejected([&](Bytes& b, const DeeReader& r) { b[sample_at(r, 3, 1)] ^= 0x10; },
                         "element #3 (id 1003): sample block checksum", false);
  // Valid numbers, checksums correct, but beyond what can be rendered: an element moved or
  // scaled by 1e17 once put the fitted camera beyond Embree's rays and ended the server.
  expect_damage_rejected([&](Bytes& b, const DeeReader&) { set_field(b, entry_at(b, 0) + entry::origin + 8, 1e17); },
                         "sample 0: centre (");
  expect_damage_rejected([&](Bytes& b, const DeeReader& r) { set_field(b, sample_at(r, 1, 2) + sample::c + 4, -2e9f); },
                         "element #1 (id 1001): sample 2: centre");
  expect_damage_rejected([&](Bytes& b, const DeeReader& r) { set_field(b, sample_at(r, 2, 1) + sample::r2, 1e17f); },
                         "element #2 (id 1002): sample 1: r2 = 9.99999984e+16 exceeds 1e+09 cells");
}

TEST(DeeFile, RefusedFilesLeaveNoDescriptorOpen) {
  // Found by fuzzing: a reader whose constructor refused the file kept its descriptor, so a
  // server scanning damaged files ran out of them.
  TempDir dir;
  write_dee(dir.file("h.dee"), demo_scene("helix"));
  std::filesystem::copy_file(dir.file("h.dee"), dir.file("cut.dee"));
  std::filesystem::resize_file(dir.file("cut.dee"), 100);
  const auto open_descriptors = [] {
    return std::distance(std::filesystem::directory_iterator("/proc/self/fd"), std::filesystem::directory_iterator{});
  };
  const auto before = open_descriptors();
  for (int i = 0; i < 200; ++i) EXPECT_THROW(DeeReader(dir.file("cut.dee")), DeeError);
  EXPECT_EQ(open_descriptors(), before);
}

TEST(DeeFile, MissingFileAndDirectoryAreClearErrors) {
  TempDir dir;
  expect_rejected(dir.file("nope.dee"), "cannot open");
  fs::create_directory(dir.file("sub.dee"));
  expect_rejected(dir.file("sub.dee"), "not a regular file");
}

TEST(DeeWriter, RejectsInvalidElementsByField) {
  TempDir dir;
  auto expect_writer_rejects = [&](Element e, const std::string& needle) {
    DeeWriter w(dir.file("w.dee"));
    try {
      w.add(e);
      ADD_FAILURE() << "writer accepted an element that should fail with: " << needle;
    } catch (const DeeError& err) {
      EXPECT_NE(std::string(err.what()).find(needle), std::string::npos) << err.what();
    }
  };
  const Element good = helix(5, 12, 10, 2, 2.5, 1.0, 2, 21);
  Element e = good;
  e.samples[3].q1 = 2.0 * e.samples[3].q1;
  expect_writer_rejects(e, "element id 5: sample 3: q1 is not a unit vector");
  e = good;
  e.samples[4].q2 = e.samples[4].q1;
  expect_writer_rejects(e, "sample 4: q1, q2 are not orthogonal");
  e = good;
  e.samples[2].r2 = -1;
  expect_writer_rejects(e, "sample 2: r2 is negative");
  e = good;
  e.samples[1].r1 = std::numeric_limits<double>::quiet_NaN();
  expect_writer_rejects(e, "sample 1: a field is NaN");
  e = good;
  e.samples.resize(1);
  expect_writer_rejects(e, "needs at least 2");
  // de-approx wrote such a file from trajectory points of 1e30, and exited 0.
  e = good;
  for (Sample& s : e.samples) s.c = 1e30 * s.c;
  expect_writer_rejects(e, "lies beyond ±1e+09 cells");
  e = good;
  e.samples[7].r1 = 5e9;
  expect_writer_rejects(e, "sample 7: r1 = 5e+09 exceeds 1e+09 cells");
  e = straight_tube(6, 40, 3, 1.5, 9);
  e.samples[2].c = e.samples[1].c + Vec3d{1e-9, 0, 0};  // distinct in double, equal in the file's float
  expect_writer_rejects(e, "after rounding to the file's precision, sample 1: centre equals");

  DeeWriter w(dir.file("w.dee"));
  w.add(good);
  EXPECT_THROW(w.add(good), DeeError);  // duplicate id
}

TEST(DeeWriter, FailedWriteLeavesTheExistingFileIntact) {
  TempDir dir;
  const DataSet d = sample_data();
  write_dee(dir.file("a.dee"), d);
  const Bytes before = read_bytes(dir.file("a.dee"));
  {
    DeeWriter w(dir.file("a.dee"));
    w.add(d.elements[0]);
    Element bad = d.elements[1];
    bad.samples[0].r1 = -1;
    EXPECT_THROW(w.add(bad), DeeError);
    // Destroyed without finish(): as if the program was stopped mid-write.
  }
  EXPECT_EQ(read_bytes(dir.file("a.dee")), before);
  EXPECT_EQ(dir.entries(), 1u) << "the temporary file was left behind";
  DeeWriter w2(dir.file("a.dee"));
  w2.add(d.elements[0]);
  w2.finish();
  EXPECT_EQ(read_dee(dir.file("a.dee")).elements.size(), 1u);
  EXPECT_EQ(dir.entries(), 1u);
}

TEST(DeeWriter, UnwritableTargetIsAClearError) {
  EXPECT_THROW(DeeWriter("/nonexistent-dir/x.dee"), DeeError);
  EXPECT_THROW(DeeWriter("ok.dee", -1.0), DeeError);
  EXPECT_THROW(DeeWriter("ok.dee", 1.0, std::string("\xff\xfe")), DeeError);
}

}  // namespace
}  // namespace de
