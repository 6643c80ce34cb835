// de-export: a .dee file (or some of its elements) as VTK PolyData files that ParaView opens:
// the centre lines as poly-lines with each sample's r1, r2, q1, q2, σ, φ and element id, and on
// request the tubelet surfaces as triangles.
//
//   de-export FILE.dee -o LINES.vtp [--elements 1,5,9] [--surfaces SURFACE.vtp]
//             [--ring-points 16] [--rings 2] [--joints miter|gap|round] [--open-ends]
#include <iostream>
#include <string>
#include <vector>

#include "core/export/element_export.h"
#include "core/geometry/dee_file.h"
#include "core/tools/cli_main.h"

namespace {

using namespace de;

constexpr const char* kUsage =
    "de-export FILE.dee -o LINES.vtp [--elements 1,5,9] [--surfaces SURFACE.vtp] [--ring-points N] [--rings N]";

std::vector<Element> load(const std::string& file, const std::vector<std::uint64_t>& ids) {
  DeeReader reader(file);
  std::vector<Element> out;
  if (ids.empty()) {
    for (std::size_t i = 0; i < reader.index().size(); ++i) out.push_back(reader.load(i));
    return out;
  }
  for (const std::uint64_t id : ids) {
    const auto pos = reader.find(id);
    if (!pos) throw CLI::ValidationError("--elements", "no element with id " + std::to_string(id) + " in " + file);
    out.push_back(reader.load(*pos));
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write elements of a .dee file as VTK PolyData (.vtp) for ParaView", "de-export"};
  std::string file, lines_out, surface_out, joints{joint_mode_name(kDefaultJoints)};
  std::string id_list;
  SurfaceSettings surface;
  bool open_ends = false;
  app.add_option("file", file, "a .dee file")->required();
  app.add_option("-o,--output", lines_out, "the centre lines' .vtp file")->required();
  auto* elements = app.add_option("--elements", id_list, "element ids, comma separated (default: all)");
  app.add_option("--surfaces", surface_out, "also write the tubelet surfaces to this .vtp file");
  app.add_option("--ring-points", surface.ring_points, "points around each section")->check(CLI::Range(3, kMaxRingPoints));
  app.add_option("--rings", surface.rings_per_tubelet, "sections along each tubelet, ends included")
      ->check(CLI::Range(2, kMaxRingsPerTubelet));
  app.add_option("--joints", joints, "how tubelets join (round joints' spheroids are not drawn)")
      ->check(CLI::IsMember({"gap", "miter", "round"}));
  app.add_flag("--open-ends", open_ends, "leave element ends open");
  return run_cli(app, argc, argv, kUsage, [&] {
    check_distinct_files({{"the .dee file", file}, {"-o", lines_out}, {"--surfaces", surface_out}});
    const std::vector<std::uint64_t> ids = *elements ? parse_element_ids(id_list, "--elements") : std::vector<std::uint64_t>{};
    const std::vector<Element> elements = load(file, ids);
    std::vector<const Element*> selected;
    for (const Element& e : elements) selected.push_back(&e);
    const VtkPolyData lines = centre_lines(selected);
    write_vtp(lines_out, lines);
    std::cout << "wrote " << lines_out << ": " << lines.lines() << " centre lines, " << lines.points.size() << " samples\n";
    if (!surface_out.empty()) {
      surface.tubelets.joints = *parse_joint_mode(joints);
      surface.tubelets.closed_ends = !open_ends;
      const VtkPolyData tubes = tubelet_surfaces(selected, surface);
      write_vtp(surface_out, tubes);
      std::cout << "wrote " << surface_out << ": " << tubes.polys() << " triangles, " << tubes.points.size() << " points\n";
    }
    return 0;
  });
}
