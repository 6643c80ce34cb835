// The .vtp writer refuses inconsistent data sets (naming what is wrong) and writes nothing then;
// a consistent one is written whole (its content is read back with VTK in tests/tools).
#include "core/export/vtk_polydata.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <unistd.h>

namespace de {
namespace {

VtkPolyData triangle_and_line() {
  VtkPolyData d;
  d.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  d.line_connectivity = {0, 1};
  d.line_offsets = {2};
  d.poly_connectivity = {0, 1, 2};
  d.poly_offsets = {3};
  d.point_data = {{"r", 1, false, {1, 2, 3}, {}}};
  d.cell_data = {{"element_id", 1, true, {}, {7, 7}}};
  return d;
}

TEST(VtkPolyData, InconsistentDataSetsAreRefusedByName) {
  EXPECT_EQ(check_polydata(triangle_and_line()), "");
  auto broken = [](auto edit) {
    VtkPolyData d = triangle_and_line();
    edit(d);
    return check_polydata(d);
  };
  EXPECT_NE(broken([](VtkPolyData& d) { d.poly_connectivity[2] = 3; }).find("point index 3 out of range"), std::string::npos);
  EXPECT_NE(broken([](VtkPolyData& d) { d.poly_connectivity[1] = -1; }).find("out of range"), std::string::npos);
  EXPECT_NE(broken([](VtkPolyData& d) { d.line_offsets = {1}; }).find("last offset"), std::string::npos);
  EXPECT_NE(broken([](VtkPolyData& d) { d.poly_offsets = {3, 2}; }).find("offsets must increase"), std::string::npos);
  EXPECT_NE(broken([](VtkPolyData& d) { d.point_data[0].reals.pop_back(); }).find("point array r: 2 values for 3 tuples"),
            std::string::npos);
  EXPECT_NE(broken([](VtkPolyData& d) { d.cell_data[0].integers.push_back(1); }).find("cell array element_id"),
            std::string::npos);
  EXPECT_NE(broken([](VtkPolyData& d) { d.point_data[0].name = "a\"b"; }).find("bad name"), std::string::npos);
}

TEST(VtkPolyData, WritesWholeOrNothing) {
  const auto dir = std::filesystem::temp_directory_path() / ("vtp_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "good.vtp").string(), bad = (dir / "bad.vtp").string();
  write_vtp(good, triangle_and_line());
  std::ifstream in(good, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("NumberOfPoints=\"3\" NumberOfVerts=\"0\" NumberOfLines=\"1\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfPolys=\"1\""), std::string::npos);
  EXPECT_EQ(text.substr(text.size() - 11), "</VTKFile>\n");
  VtkPolyData d = triangle_and_line();
  d.poly_connectivity[0] = 9;
  EXPECT_THROW(write_vtp(bad, d), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(bad));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace de
