// Scalar-field files: round trips in every layout, and every bad file rejected by name.
#include "approx/field/field_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "approx/field/hdf5_file.h"
#include "approx/field/synthetic_fields.h"
#include "tests/unit/support/temp_dir.h"

namespace de {
namespace {

ScalarField small_field() {
  ScalarField f;
  f.dims = {5, 3, 4};
  f.spacing = {0.5, 1, 2};
  f.periodic = false;
  f.values.resize(f.size());
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 5; ++i) f.values[f.index(i, j, k)] = 100 * i + 10 * j + k + 0.25;
  return f;
}

void expect_rejected(const std::function<void()>& fn, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "accepted; expected an error containing: " << needle;
  } catch (const FieldError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

TEST(FieldIo, RawRoundTripInEveryTypeAndOrder) {
  TempDir dir;
  const ScalarField f = small_field();
  for (RawType t : {RawType::float32, RawType::float64})
    for (RawOrder o : {RawOrder::c, RawOrder::fortran}) {
      const std::string path = dir.file("f.raw");
      write_field_raw(path, f, t, o);
      const ScalarField g = read_field(path);
      EXPECT_EQ(g.dims, f.dims);
      EXPECT_EQ(g.spacing, f.spacing);
      EXPECT_EQ(g.periodic, f.periodic);
      EXPECT_EQ(g.values, f.values) << "values chosen to be exact in float32";
    }
}

TEST(FieldIo, COrderMeansZFastest) {
  TempDir dir;
  // Two points along z only: in C order they are adjacent in the file.
  write_text(dir.file("c.raw.json"), R"({"dims": [2, 2, 2], "dtype": "float64", "order": "C"})");
  const double v[8] = {0, 1, 2, 3, 4, 5, 6, 7};
  std::ofstream(dir.file("c.raw"), std::ios::binary).write(reinterpret_cast<const char*>(v), sizeof v);
  const ScalarField f = read_field(dir.file("c.raw"));
  EXPECT_EQ(f.at(0, 0, 1), 1);  // (i, j, k) = (0, 0, 1) is element 1 in C order
  EXPECT_EQ(f.at(1, 0, 0), 4);
  EXPECT_TRUE(f.periodic) << "periodic by default";
}

TEST(FieldIo, Hdf5RoundTripAndDatasetChoice) {
  TempDir dir;
  const ScalarField f = small_field();
  write_field_h5(dir.file("f.h5"), f);
  const ScalarField g = read_field(dir.file("f.h5"));
  EXPECT_EQ(g.dims, f.dims);
  EXPECT_EQ(g.spacing, f.spacing);
  EXPECT_EQ(g.periodic, f.periodic);
  EXPECT_EQ(g.values, f.values);
  EXPECT_EQ(read_field(dir.file("f.h5"), "phi").values, f.values);
  expect_rejected([&] { read_field(dir.file("f.h5"), "temperature"); }, "no dataset 'temperature'");
  {
    // Two 3-D datasets: the reader must be told which.
    const H5Handle file = h5_create_file(dir.file("two.h5"));
    const std::vector<double> v(8, 1.0);
    h5_write(file.get(), "a", H5T_NATIVE_DOUBLE, {2, 2, 2}, v.data());
    h5_write(file.get(), "b", H5T_NATIVE_DOUBLE, {2, 2, 2}, v.data());
    h5_write(file.get(), "flat", H5T_NATIVE_DOUBLE, {8}, v.data());
  }
  expect_rejected([&] { read_field(dir.file("two.h5")); }, "2 3-D datasets");
  EXPECT_EQ(read_field(dir.file("two.h5"), "b").size(), 8u);
  expect_rejected([&] { read_field(dir.file("two.h5"), "flat"); }, "1-D, not 3-D");
}

TEST(FieldIo, RejectsBadRawFilesByName) {
  TempDir dir;
  const ScalarField f = small_field();
  const std::string path = dir.file("f.raw");
  write_field_raw(path, f);
  {  // truncated data
    std::filesystem::resize_file(path, 100);
    expect_rejected([&] { read_field(path); }, "is 100 bytes, but dims 5x3x4 of float64 need 480");
  }
  write_field_raw(path, f);
  write_text(path + ".json", R"({"dims": [5, 3, 5], "dtype": "float64"})");
  expect_rejected([&] { read_field(path); }, "need 600");
  write_text(path + ".json", R"({"dims": [5, 3], "dtype": "float64"})");
  expect_rejected([&] { read_field(path); }, "'dims' must be three integers");
  write_text(path + ".json", R"({"dims": [0, 3, 4], "dtype": "float64"})");
  expect_rejected([&] { read_field(path); }, "dims[0] = 0 is outside");
  write_text(path + ".json", R"({"dims": [100000, 100000, 100000], "dtype": "float64"})");
  expect_rejected([&] { read_field(path); }, "is outside 2..");
  write_text(path + ".json", R"({"dims": [5, 3, 4], "dtype": "int16"})");
  expect_rejected([&] { read_field(path); }, "'dtype'");
  write_text(path + ".json", R"({"dims": [5, 3, 4], "dtype": "float64", "spacing": [1, -1, 1]})");
  expect_rejected([&] { read_field(path); }, "spacing[1]");
  write_text(path + ".json", R"({"dims": [5, 3, 4], "dtype": "float64", "order": "X"})");
  expect_rejected([&] { read_field(path); }, "'order'");
  // Found by fuzzing: a non-string order escaped as nlohmann's type_error.
  write_text(path + ".json", R"({"dims": [5, 3, 4], "dtype": "float64", "order": ["C"]})");
  expect_rejected([&] { read_field(path); }, "'order'");
  write_text(path + ".json", "{not json");
  expect_rejected([&] { read_field(path); }, "not valid JSON");
  std::filesystem::remove(path + ".json");
  expect_rejected([&] { read_field(path); }, "sidecar");
  expect_rejected([&] { read_field(dir.file("missing.raw")); }, "no such file");
}

TEST(FieldIo, RejectsNaNNamingThePoint) {
  TempDir dir;
  ScalarField f = small_field();
  write_field_raw(dir.file("f.raw"), f);
  f.values[f.index(3, 1, 2)] = std::numeric_limits<double>::quiet_NaN();
  // Written by hand (the writer refuses NaN): patch the raw file.
  {
    std::fstream io(dir.file("f.raw"), std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(std::streamoff(8 * f.index(3, 1, 2)));
    const double nan = f.values[f.index(3, 1, 2)];
    io.write(reinterpret_cast<const char*>(&nan), 8);
  }
  expect_rejected([&] { read_field(dir.file("f.raw")); }, "value at grid point (3, 1, 2) is nan");
  expect_rejected([&] { write_field_h5(dir.file("n.h5"), f); }, "grid point (3, 1, 2)");
  EXPECT_FALSE(std::filesystem::exists(dir.file("n.h5")));
}

TEST(FieldIo, RejectsValuesWhoseGradientsWouldOverflow) {
  // 1e300 is finite, but its differences and squares are not: de-extract crashed in the gradient.
  TempDir dir;
  ScalarField f = small_field();
  f.values[f.index(1, 2, 3)] = 1e300;
  EXPECT_NE(check_field(f).find("grid point (1, 2, 3) is 1e+300, beyond"), std::string::npos) << check_field(f);
  expect_rejected([&] { write_field_h5(dir.file("big.h5"), f); }, "grid point (1, 2, 3)");
  f.values[f.index(1, 2, 3)] = -1e150;
  EXPECT_EQ(check_field(f), "") << "the bound itself is fine";
}

TEST(FieldIo, MissingFilesAndIntegerDatasetsAreNamedAsSuch) {
  TempDir dir;
  expect_rejected([&] { read_field(dir.file("none.h5")); }, "none.h5: no such file");
  // An HDF5 file whose only 3-D dataset holds integers (a trajectory file's labels) is no field.
  {
    const H5Handle file = h5_create_file(dir.file("labels.h5"));
    std::vector<std::int32_t> labels(4 * 5 * 6, 1);
    h5_write(file.get(), "labels", H5T_NATIVE_INT32, {6, 5, 4}, labels.data());
  }
  expect_rejected([&] { read_field(dir.file("labels.h5")); }, "labels.h5: dataset 'labels' does not hold floating-point values");
}

TEST(FieldIo, RejectsBadHdf5Files) {
  TempDir dir;
  write_text(dir.file("text.h5"), "this is not hdf5");
  expect_rejected([&] { read_field(dir.file("text.h5")); }, "not an HDF5 file");
  write_field_h5(dir.file("ok.h5"), small_field());
  std::filesystem::copy_file(dir.file("ok.h5"), dir.file("cut.h5"));
  std::filesystem::resize_file(dir.file("cut.h5"), std::filesystem::file_size(dir.file("ok.h5")) / 2);
  EXPECT_THROW(read_field(dir.file("cut.h5")), FieldError);
}

TEST(FieldIo, FailedWritesLeaveNoFileAndKeepTheOldOne) {
  TempDir dir;
  const ScalarField f = small_field();
  write_field_h5(dir.file("keep.h5"), f);
  const auto size = std::filesystem::file_size(dir.file("keep.h5"));
  ScalarField bad = f;
  bad.values.pop_back();
  EXPECT_THROW(write_field_h5(dir.file("keep.h5"), bad), FieldError);
  EXPECT_EQ(std::filesystem::file_size(dir.file("keep.h5")), size);
  EXPECT_EQ(read_field(dir.file("keep.h5")).values, f.values);
  EXPECT_THROW(write_field_h5(dir.file("no/such/dir/x.h5"), f), FieldError);
  EXPECT_EQ(dir.entries(), 1u) << "a temporary file was left behind";
}

}  // namespace
}  // namespace de
