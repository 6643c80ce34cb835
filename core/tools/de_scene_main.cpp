// de-scene: writes the built-in scenes as .dee files, and inspects .dee files: validates every
// element and builds its tubelets (de-render draws them).
//
//   de-scene make NAME -o OUT.dee [--seed S]
//   de-scene inspect FILE.dee [--joints gap|miter|round] [--open-ends]
#include <chrono>
#include <iostream>
#include <string>
#include <vector>

#include "core/demo/demo_scenes.h"
#include "core/geometry/dee_file.h"
#include "core/geometry/tubelet.h"
#include "core/tools/cli_main.h"

namespace {

using namespace de;

constexpr const char* kUsage =
    "de-scene make NAME -o OUT.dee [--seed S] [--count N]     NAME: straight, helix, torus, population\n"
    "       de-scene inspect FILE.dee [--joints gap|miter|round] [--open-ends]";

// count: the population's size (0: the demo's 200), in a 128³ box as a 128³ DNS's are.
int make(const std::string& name, const std::string& out, std::uint64_t seed, int count) {
  if (count > 0 && name != "population") throw CLI::ValidationError("--count", "only the population has a count");
  const DataSet d = count > 0 ? random_population(count, seed) : demo_scene(name, seed);
  write_dee(out, d);
  std::size_t samples = 0;
  for (const Element& e : d.elements) samples += e.samples.size();
  std::cout << "wrote " << out << ": " << d.elements.size() << " elements, " << samples << " samples\n";
  return 0;
}

int inspect(const std::string& file, const TubeletSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  DeeReader reader(file);
  std::vector<Tubelet> tubelets;
  std::size_t samples = 0;
  for (std::size_t i = 0; i < reader.index().size(); ++i) {
    const Element e = reader.load(i);
    samples += e.samples.size();
    append_tubelets(e, std::uint32_t(i), settings, tubelets);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::size_t segments = 0, round_joints = 0;
  for (std::size_t i = 0; i < reader.index().size(); ++i) segments += reader.index()[i].sample_count - 1;
  for (const Tubelet& tb : tubelets) round_joints += tb.joint.present();
  std::cout << file << ": valid, " << reader.index().size() << " elements, " << samples << " samples, " << tubelets.size()
            << " tubelets after subdivision (" << double(tubelets.size()) / double(segments) << " per segment), " << round_joints
            << " round joints (" << ms << " ms to read and build)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write the built-in scenes as .dee files; validate .dee files", "de-scene"};
  app.require_subcommand(1);

  std::string name, out;
  std::uint64_t seed = 1;
  CLI::App* make_cmd = app.add_subcommand("make", "write a built-in scene");
  make_cmd->add_option("name", name, "straight, helix, torus or population")
      ->required()
      ->check(CLI::IsMember(demo_scene_names()));
  make_cmd->add_option("-o,--output", out, "the .dee file to write")->required();
  make_cmd->add_option("--seed", seed, "seed of the random population");
  int count = 0;
  make_cmd->add_option("--count", count, "elements of the random population (default 200)")->check(CLI::Range(1, 1000000));

  std::string file;
  std::string joints{joint_mode_name(kDefaultJoints)};
  bool open_ends = false;
  CLI::App* inspect_cmd = app.add_subcommand("inspect", "validate a .dee file and build its tubelets");
  inspect_cmd->add_option("file", file, "a .dee file")->required();
  inspect_cmd->add_option("--joints", joints, "how tubelets join")->check(CLI::IsMember({"gap", "miter", "round"}));
  inspect_cmd->add_flag("--open-ends", open_ends, "leave element ends open");

  return run_cli(app, argc, argv, kUsage, [&] {
    if (make_cmd->parsed()) return make(name, out, seed, count);
    TubeletSettings settings;
    settings.joints = *parse_joint_mode(joints);
    settings.closed_ends = !open_ends;
    return inspect(file, settings);
  });
}
