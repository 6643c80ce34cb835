#include "core/export/vtk_polydata.h"

#include <bit>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "core/util/atomic_file.h"

namespace de {

namespace {

// The appended block: each array as a 64-bit byte count, then its bytes (little-endian hosts:
// the values as they are in memory).
class AppendedData {
 public:
  template <class T>
  std::size_t add(const std::vector<T>& values) {
    const std::size_t offset = bytes_.size();
    const std::uint64_t n = values.size() * sizeof(T);
    append(&n, sizeof n);
    append(values.data(), std::size_t(n));
    return offset;
  }
  std::size_t add_points(const std::vector<std::array<double, 3>>& points) {
    std::vector<double> flat;
    flat.reserve(3 * points.size());
    for (const auto& p : points) flat.insert(flat.end(), p.begin(), p.end());
    return add(flat);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  void append(const void* data, std::size_t n) { bytes_.append(static_cast<const char*>(data), n); }
  std::string bytes_;
};

std::string array_tag(const std::string& name, const char* type, int components, std::size_t offset) {
  std::ostringstream s;
  s << "<DataArray type=\"" << type << "\"";
  if (!name.empty()) s << " Name=\"" << name << "\"";
  if (components != 1) s << " NumberOfComponents=\"" << components << "\"";
  s << " format=\"appended\" offset=\"" << offset << "\"/>\n";
  return s.str();
}

std::string arrays_xml(const std::vector<VtkArray>& arrays, AppendedData& data) {
  std::string xml;
  for (const VtkArray& a : arrays) {
    const std::size_t offset = a.integer ? data.add(a.integers) : data.add(a.reals);
    xml += "        " + array_tag(a.name, a.integer ? "Int64" : "Float64", a.components, offset);
  }
  return xml;
}

std::string check_cells(const std::vector<std::int64_t>& connectivity, const std::vector<std::int64_t>& offsets,
                        std::size_t points, const char* what) {
  std::int64_t last = 0;
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    if (offsets[i] <= last && !(i == 0 && offsets[i] == 0))
      return std::string(what) + " " + std::to_string(i) + ": offsets must increase";
    last = offsets[i];
  }
  if (std::size_t(last) != connectivity.size()) return std::string(what) + ": the last offset is not the connectivity's size";
  for (const std::int64_t k : connectivity)
    if (k < 0 || std::size_t(k) >= points) return std::string(what) + ": point index " + std::to_string(k) + " out of range";
  return {};
}

std::string check_arrays(const std::vector<VtkArray>& arrays, std::size_t tuples, const char* what) {
  for (const VtkArray& a : arrays) {
    if (a.name.empty() || a.name.find_first_of("<>&\"") != std::string::npos)
      return std::string(what) + " array: bad name '" + a.name + "'";
    if (a.components < 1) return std::string(what) + " array " + a.name + ": no components";
    const std::size_t n = a.integer ? a.integers.size() : a.reals.size();
    if (n != tuples * std::size_t(a.components))
      return std::string(what) + " array " + a.name + ": " + std::to_string(n) + " values for " + std::to_string(tuples) +
             " tuples";
  }
  return {};
}

}  // namespace

std::string check_polydata(const VtkPolyData& d) {
  if (std::string e = check_cells(d.line_connectivity, d.line_offsets, d.points.size(), "line"); !e.empty()) return e;
  if (std::string e = check_cells(d.poly_connectivity, d.poly_offsets, d.points.size(), "polygon"); !e.empty()) return e;
  if (std::string e = check_arrays(d.point_data, d.points.size(), "point"); !e.empty()) return e;
  return check_arrays(d.cell_data, d.lines() + d.polys(), "cell");
}

void write_vtp(const std::string& path, const VtkPolyData& d) {
  if (const std::string bad = check_polydata(d); !bad.empty()) throw std::invalid_argument("VTK data set: " + bad);
  static_assert(sizeof(double) == 8 && sizeof(std::int64_t) == 8);
  static_assert(std::endian::native == std::endian::little, "the appended block is written as the values lie in memory");
  AppendedData data;
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
      << "  <PolyData>\n"
      << "    <Piece NumberOfPoints=\"" << d.points.size() << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << d.lines()
      << "\" NumberOfStrips=\"0\" NumberOfPolys=\"" << d.polys() << "\">\n";
  xml << "      <PointData>\n" << arrays_xml(d.point_data, data) << "      </PointData>\n";
  xml << "      <CellData>\n" << arrays_xml(d.cell_data, data) << "      </CellData>\n";
  xml << "      <Points>\n        " << array_tag("Points", "Float64", 3, data.add_points(d.points)) << "      </Points>\n";
  auto cells = [&](const char* tag, const std::vector<std::int64_t>& connectivity, const std::vector<std::int64_t>& offsets) {
    const std::size_t c = data.add(connectivity), o = data.add(offsets);
    xml << "      <" << tag << ">\n        " << array_tag("connectivity", "Int64", 1, c) << "        "
        << array_tag("offsets", "Int64", 1, o) << "      </" << tag << ">\n";
  };
  cells("Lines", d.line_connectivity, d.line_offsets);
  cells("Polys", d.poly_connectivity, d.poly_offsets);
  xml << "    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";
  std::string file = xml.str();
  file += data.bytes();
  file += "\n  </AppendedData>\n</VTKFile>\n";
  write_file_atomically(path, file.data(), file.size());
}

}  // namespace de
