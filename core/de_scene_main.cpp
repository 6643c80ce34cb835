// de-scene: writes the built-in scenes as .dee files, and inspects .dee files: validates every
// element and builds its tubelets (de-render draws them).
//
//   de-scene make NAME -o OUT.dee [--seed S]
//   de-scene inspect FILE.dee [--no-shorten] [--caps]
#include <algorithm>
#include <chrono>
#include <iostream>
#include <string>
#include <vector>

#include "core/dee_file.h"
#include "core/test_scenes.h"
#include "core/tubelet.h"

namespace {

using namespace de;

int usage(const std::string& problem) {
  if (!problem.empty()) std::cerr << "de-scene: " << problem << "\n";
  std::cerr << "usage: de-scene make NAME -o OUT.dee [--seed S]     NAME: straight, helix, torus, population\n"
               "       de-scene inspect FILE.dee [--no-shorten] [--caps]\n";
  return 2;
}

int make(int argc, char** argv) {
  std::string name, out;
  std::uint64_t seed = 1;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" && i + 1 < argc) out = argv[++i];
    else if (a == "--seed" && i + 1 < argc) {
      char* end = nullptr;
      seed = std::strtoull(argv[++i], &end, 10);
      if (*end != '\0') return usage("--seed takes a non-negative integer");
    } else if (!a.empty() && a[0] != '-' && name.empty()) name = a;
    else return usage("unexpected argument '" + a + "'");
  }
  if (name.empty() || out.empty()) return usage("make needs a scene NAME and -o OUT.dee");
  if (std::find(demo_scene_names().begin(), demo_scene_names().end(), name) == demo_scene_names().end())
    return usage("unknown scene '" + name + "'");
  const DataSet d = demo_scene(name, seed);
  write_dee(out, d);
  std::size_t samples = 0;
  for (const Element& e : d.elements) samples += e.samples.size();
  std::cout << "wrote " << out << ": " << d.elements.size() << " elements, " << samples << " samples\n";
  return 0;
}

int inspect(int argc, char** argv) {
  std::string file;
  TubeletSettings settings;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-shorten") settings.shorten = 0;
    else if (a == "--caps") settings.caps = true;
    else if (!a.empty() && a[0] != '-' && file.empty()) file = a;
    else return usage("unexpected argument '" + a + "'");
  }
  if (file.empty()) return usage("inspect needs a .dee FILE");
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
  std::cout << file << ": valid, " << reader.index().size() << " elements, " << samples << " samples, "
            << tubelets.size() << " tubelets after subdivision (" << ms << " ms to read and build)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage("");
  const std::string cmd = argv[1];
  try {
    if (cmd == "make") return make(argc - 2, argv + 2);
    if (cmd == "inspect") return inspect(argc - 2, argv + 2);
    if (cmd == "-h" || cmd == "--help") return usage("");
    return usage("unknown command '" + cmd + "'");
  } catch (const std::exception& e) {
    std::cerr << "de-scene: " << e.what() << "\n";
    return 1;
  }
}
