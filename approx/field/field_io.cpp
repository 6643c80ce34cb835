#include "approx/field/field_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "approx/field/field_block.h"
#include "approx/field/hdf5_file.h"
#include "core/util/atomic_file.h"

namespace de {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw FieldError(path + ": " + what); }

void check_or_fail(const std::string& path, const ScalarField& f) {
  if (std::string bad = check_field(f); !bad.empty()) fail(path, bad);
}

// Reorders values between x-fastest (ours) and C order over (x, y, z) (z fastest).
std::vector<double> c_to_x_fastest(const std::vector<double>& c, const std::array<int, 3>& d) {
  std::vector<double> out(c.size());
  for (int i = 0; i < d[0]; ++i)
    for (int j = 0; j < d[1]; ++j)
      for (int k = 0; k < d[2]; ++k)
        out[std::size_t(i) + std::size_t(d[0]) * (j + std::size_t(d[1]) * k)] = c[(std::size_t(i) * d[1] + j) * d[2] + k];
  return out;
}
std::vector<double> x_fastest_to_c(const std::vector<double>& x, const std::array<int, 3>& d) {
  std::vector<double> out(x.size());
  for (int i = 0; i < d[0]; ++i)
    for (int j = 0; j < d[1]; ++j)
      for (int k = 0; k < d[2]; ++k)
        out[(std::size_t(i) * d[1] + j) * d[2] + k] = x[std::size_t(i) + std::size_t(d[0]) * (j + std::size_t(d[1]) * k)];
  return out;
}

// What a raw field's sidecar says, checked against the file's size.
struct RawSource {
  GridShape shape;
  std::size_t bytes_per = 8;
  bool c_order = false;
};

RawSource open_raw(const std::string& path) {
  const std::string sidecar = path + ".json";
  std::ifstream js(sidecar);
  if (!js) fail(sidecar, "cannot open the JSON sidecar that describes the raw field");
  json meta;
  try {
    meta = json::parse(js);
  } catch (const json::exception& e) {
    fail(sidecar, std::string("not valid JSON: ") + e.what());
  }
  auto need = [&](const char* key) -> const json& {
    if (!meta.is_object() || !meta.contains(key)) fail(sidecar, std::string("missing field '") + key + "'");
    return meta[key];
  };
  const json& dims = need("dims");
  if (!dims.is_array() || dims.size() != 3 ||
      !std::all_of(dims.begin(), dims.end(), [](const json& v) { return v.is_number_integer(); }))
    fail(sidecar, "'dims' must be three integers [nx, ny, nz]");
  const std::array<std::int64_t, 3> d = {dims[0].get<std::int64_t>(), dims[1].get<std::int64_t>(), dims[2].get<std::int64_t>()};
  const json& dtype = need("dtype");
  if (!dtype.is_string() || (dtype != "float32" && dtype != "float64"))
    fail(sidecar, "'dtype' must be \"float32\" or \"float64\"");
  const json order = meta.value("order", json("F"));
  if (order != "C" && order != "F") fail(sidecar, "'order' must be \"C\" or \"F\"");
  Vec3d spacing{1, 1, 1};
  if (meta.contains("spacing")) {
    const json& s = meta["spacing"];
    if (!s.is_array() || s.size() != 3 || !std::all_of(s.begin(), s.end(), [](const json& v) { return v.is_number(); }))
      fail(sidecar, "'spacing' must be three numbers [dx, dy, dz]");
    spacing = {s[0].get<double>(), s[1].get<double>(), s[2].get<double>()};
  }
  if (meta.contains("periodic") && !meta["periodic"].is_boolean()) fail(sidecar, "'periodic' must be true or false");
  if (std::string bad = check_field_shape(d, spacing); !bad.empty()) fail(sidecar, bad);

  RawSource src;
  src.shape.dims = {int(d[0]), int(d[1]), int(d[2])};
  src.shape.spacing = spacing;
  src.shape.periodic = meta.value("periodic", true);
  src.bytes_per = dtype == "float32" ? 4 : 8;
  src.c_order = order == "C";
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot read the raw field: " + ec.message());
  if (size != src.shape.size() * src.bytes_per)
    fail(path, "is " + std::to_string(size) + " bytes, but dims " + std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" +
                   std::to_string(d[2]) + " of " + dtype.get<std::string>() + " need " +
                   std::to_string(src.shape.size() * src.bytes_per));
  return src;
}

// `count` values of the raw file from value `first` on, as doubles.
void read_raw_values(std::ifstream& in, const std::string& path, const RawSource& src, std::size_t first, std::size_t count,
                     double* out) {
  std::vector<char> raw(count * src.bytes_per);
  in.seekg(std::streamoff(first * src.bytes_per));
  if (!in.read(raw.data(), std::streamsize(raw.size()))) fail(path, "read failed (truncated?)");
  for (std::size_t n = 0; n < count; ++n) {
    if (src.bytes_per == 4) {
      float x;
      std::memcpy(&x, raw.data() + 4 * n, 4);
      out[n] = x;
    } else {
      std::memcpy(&out[n], raw.data() + 8 * n, 8);
    }
  }
}

ScalarField read_raw(const std::string& path) {
  const RawSource src = open_raw(path);
  ScalarField f;
  static_cast<GridShape&>(f) = src.shape;
  std::ifstream in(path, std::ios::binary);
  std::vector<double> v(f.size());
  read_raw_values(in, path, src, 0, v.size(), v.data());
  f.values = src.c_order ? c_to_x_fastest(v, f.dims) : std::move(v);
  check_or_fail(path, f);
  return f;
}

// The runs of whole planes of the file that make up planes first .. first + planes − 1 of a
// block (two where it wraps round a periodic grid): (plane in the file, slot in the block, count).
struct PlaneCopy {
  int plane, slot, count;
};
std::vector<PlaneCopy> plane_copies(const GridShape& f, const std::string& path, int first, int planes) {
  const int nz = f.dims[2];
  if (planes < 1 || planes > nz || (!f.periodic && (first < 0 || first + planes > nz)))
    fail(path, "planes " + std::to_string(first) + " .. " + std::to_string(first + planes - 1) + " are not in a field of " +
                   std::to_string(nz) + " planes");
  std::vector<PlaneCopy> out;
  for (int slot = 0; slot < planes;) {
    const int k = ((first + slot) % nz + nz) % nz, count = std::min(planes - slot, nz - k);
    out.push_back({k, slot, count});
    slot += count;
  }
  return out;
}

FieldBlock read_raw_block(const std::string& path, int first, int planes) {
  const RawSource src = open_raw(path);
  FieldBlock b{src.shape, first, planes, {}};
  const std::size_t plane = src.shape.plane_size();
  b.values.resize(plane * std::size_t(planes));
  std::ifstream in(path, std::ios::binary);
  const int nx = src.shape.dims[0], ny = src.shape.dims[1], nz = src.shape.dims[2];
  for (const PlaneCopy& c : plane_copies(src.shape, path, first, planes)) {
    if (!src.c_order) {  // x fastest: the planes lie one after another
      read_raw_values(in, path, src, plane * std::size_t(c.plane), plane * std::size_t(c.count),
                      b.values.data() + plane * std::size_t(c.slot));
      continue;
    }
    // z fastest: each (x, y) column holds a run of the planes.
    std::vector<double> column(std::size_t(c.count));
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        read_raw_values(in, path, src, (std::size_t(i) * ny + j) * nz + std::size_t(c.plane), column.size(), column.data());
        for (int s = 0; s < c.count; ++s)
          b.values[std::size_t(i) + std::size_t(nx) * (j + std::size_t(ny) * std::size_t(c.slot + s))] = column[std::size_t(s)];
      }
  }
  if (std::string bad = check_block(b); !bad.empty()) fail(path, bad);
  return b;
}

// An HDF5 field's dataset, found and checked, and its shape.
struct H5Source {
  H5Handle file;
  std::string dataset;
  GridShape shape;
};

H5Source open_h5(const std::string& path, std::string dataset) {
  H5Handle file = h5_open_file(path);
  if (dataset.empty()) {
    // The only 3-D dataset at the root.
    std::vector<std::string> found;
    H5Literate(
        file.get(), H5_INDEX_NAME, H5_ITER_NATIVE, nullptr,
        [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
          static_cast<std::vector<std::string>*>(data)->push_back(name);
          return 0;
        },
        &found);
    std::vector<std::string> three_d;
    for (const std::string& n : found) {
      H5Handle set(H5Dopen2(file.get(), n.c_str(), H5P_DEFAULT), H5Dclose);  // groups fail to open
      if (set.valid() && h5_dims(file.get(), n).size() == 3) three_d.push_back(n);
    }
    // A DNS file holds the scalar "phi" beside its dissipation "chi": the scalar is the field.
    if (std::find(three_d.begin(), three_d.end(), "phi") != three_d.end()) three_d = {"phi"};
    if (three_d.size() != 1)
      fail(path, "has " + std::to_string(three_d.size()) + " 3-D datasets at its root; name one (FILE.h5 with --dataset NAME)");
    dataset = three_d[0];
  }
  if (!h5_exists(file.get(), dataset)) fail(path, "has no dataset '" + dataset + "'");
  const auto dims = h5_dims(file.get(), dataset);
  if (dims.size() != 3) fail(path, "dataset '" + dataset + "' is " + std::to_string(dims.size()) + "-D, not 3-D");
  // HDF5 stores C order: dims are (nz, ny, nx) with x fastest.
  const std::array<std::int64_t, 3> d = {std::int64_t(dims[2]), std::int64_t(dims[1]), std::int64_t(dims[0])};
  H5Handle set(H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
  // A scalar field holds floating-point values; integer data (a trajectory file's labels, a
  // mask) is not one.
  const H5Handle type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_FLOAT)
    fail(path, "dataset '" + dataset + "' does not hold floating-point values, so it is not a scalar field");
  Vec3d spacing{1, 1, 1};
  if (h5_attr_exists(set.get(), "spacing")) {
    const auto s = h5_attr_read_doubles(set.get(), "spacing");
    if (s.size() != 3) fail(path, "attribute 'spacing' of '" + dataset + "' must hold 3 numbers");
    spacing = {s[0], s[1], s[2]};
  }
  if (std::string bad = check_field_shape(d, spacing); !bad.empty()) fail(path, "dataset '" + dataset + "': " + bad);
  H5Source src{std::move(file), dataset, {}};
  src.shape.dims = {int(d[0]), int(d[1]), int(d[2])};
  src.shape.spacing = spacing;
  src.shape.periodic = true;
  if (h5_attr_exists(set.get(), "periodic")) {
    const auto p = h5_attr_read_doubles(set.get(), "periodic");
    if (p.size() != 1) fail(path, "attribute 'periodic' must be one number (0 or 1)");
    src.shape.periodic = p[0] != 0;
  }
  return src;
}

ScalarField read_h5(const std::string& path, const std::string& dataset) {
  try {
    const H5Source src = open_h5(path, dataset);
    ScalarField f;
    static_cast<GridShape&>(f) = src.shape;
    f.values.resize(f.size());
    h5_read(src.file.get(), src.dataset, H5T_NATIVE_DOUBLE, f.values.data(), f.values.size());
    check_or_fail(path, f);
    return f;
  } catch (const H5Error& e) {
    fail(path, e.what());
  }
}

FieldBlock read_h5_block(const std::string& path, const std::string& dataset, int first, int planes) {
  try {
    const H5Source src = open_h5(path, dataset);
    FieldBlock b{src.shape, first, planes, {}};
    const std::size_t plane = src.shape.plane_size();
    b.values.resize(plane * std::size_t(planes));
    for (const PlaneCopy& c : plane_copies(src.shape, path, first, planes))
      h5_read_rows(src.file.get(), src.dataset, H5T_NATIVE_DOUBLE, hsize_t(c.plane), hsize_t(c.count),
                   b.values.data() + plane * std::size_t(c.slot));
    if (std::string bad = check_block(b); !bad.empty()) fail(path, "dataset '" + src.dataset + "': " + bad);
    return b;
  } catch (const H5Error& e) {
    fail(path, e.what());
  }
}

}  // namespace

bool is_hdf5_path(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".h5" || ext == ".hdf5";
}

void write_field(const std::string& path, const ScalarField& f, RawType type) {
  if (is_hdf5_path(path)) write_field_h5(path, f);
  else write_field_raw(path, f, type);
}

ScalarField read_field(const std::string& path, const std::string& dataset) {
  if (!fs::exists(path)) fail(path, "no such file");
  return is_hdf5_path(path) ? read_h5(path, dataset) : read_raw(path);
}

GridShape read_field_shape(const std::string& path, const std::string& dataset) {
  if (!fs::exists(path)) fail(path, "no such file");
  if (!is_hdf5_path(path)) return open_raw(path).shape;
  try {
    return open_h5(path, dataset).shape;
  } catch (const H5Error& e) {
    fail(path, e.what());
  }
}

FieldBlock read_field_block(const std::string& path, const std::string& dataset, int first, int planes) {
  if (!fs::exists(path)) fail(path, "no such file");
  return is_hdf5_path(path) ? read_h5_block(path, dataset, first, planes) : read_raw_block(path, first, planes);
}

void write_field_h5(const std::string& path, const ScalarField& f, const std::string& dataset) {
  check_or_fail(path, f);
  const std::string tmp = temporary_path_beside(path);
  try {
    {
      const H5Handle file = h5_create_file(tmp);
      h5_write(file.get(), dataset, H5T_NATIVE_DOUBLE, {hsize_t(f.dims[2]), hsize_t(f.dims[1]), hsize_t(f.dims[0])},
               f.values.data());
      H5Handle set(H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
      h5_attr_write(set.get(), "spacing", std::vector<double>{f.spacing.x, f.spacing.y, f.spacing.z});
      h5_attr_write(set.get(), "periodic", std::vector<double>{f.periodic ? 1.0 : 0.0});
    }
    move_into_place(tmp, path);
  } catch (const std::exception& e) {
    discard_temporary(tmp);
    fail(path, e.what());
  }
}

void write_field_raw(const std::string& path, const ScalarField& f, RawType type, RawOrder order) {
  check_or_fail(path, f);
  const std::vector<double> v = order == RawOrder::c ? x_fastest_to_c(f.values, f.dims) : f.values;
  std::vector<char> bytes(v.size() * (type == RawType::float32 ? 4 : 8));
  for (std::size_t n = 0; n < v.size(); ++n) {
    if (type == RawType::float32) {
      const float x = float(v[n]);
      std::memcpy(bytes.data() + 4 * n, &x, 4);
    } else {
      std::memcpy(bytes.data() + 8 * n, &v[n], 8);
    }
  }
  const json meta = {{"dims", {f.dims[0], f.dims[1], f.dims[2]}},
                     {"dtype", type == RawType::float32 ? "float32" : "float64"},
                     {"order", order == RawOrder::c ? "C" : "F"},
                     {"spacing", {f.spacing.x, f.spacing.y, f.spacing.z}},
                     {"periodic", f.periodic}};
  const std::string text = meta.dump(2) + "\n";
  write_file_atomically(path, bytes.data(), bytes.size());
  write_file_atomically(path + ".json", text.data(), text.size());
}

}  // namespace de
