// de-scene: the geometry demo until the renderer lands. Writes the built-in scenes as .dee files
// and inspects .dee files: validates every element, builds the tubelets, and can ray cast a
// small grey-scale preview with the tubelet intersector (brute force over bounding boxes).
//
//   de-scene make NAME -o OUT.dee [--seed S]
//   de-scene inspect FILE.dee [--no-shorten] [--caps] [--preview OUT.pgm] [--size WxH]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "core/dee_file.h"
#include "core/test_scenes.h"
#include "core/tubelet.h"
#include "core/tubelet_intersect.h"

namespace {

using namespace de;

int usage(const std::string& problem) {
  if (!problem.empty()) std::cerr << "de-scene: " << problem << "\n";
  std::cerr << "usage: de-scene make NAME -o OUT.dee [--seed S]     NAME: straight, helix, torus, population\n"
               "       de-scene inspect FILE.dee [--no-shorten] [--caps] [--preview OUT.pgm] [--size WxH]\n";
  return 2;
}

bool slab_hit(const Box3f& b, const Vec3f& o, const Vec3f& inv_d) {
  float t0 = 0, t1 = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 3; ++i) {
    float a = (b.lo[i] - o[i]) * inv_d[i], c = (b.hi[i] - o[i]) * inv_d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  return t0 <= t1;
}

// A headlight view from the +x+y+z diagonal onto the data set's bounds, written as binary PGM.
void write_preview(const std::vector<Tubelet>& tubelets, int width, int height, const std::string& path) {
  std::vector<Box3f> boxes;
  Vec3f lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};
  for (const Tubelet& t : tubelets) {
    boxes.push_back(tubelet_bounds(t));
    lo = vmin(lo, boxes.back().lo);
    hi = vmax(hi, boxes.back().hi);
  }
  const Vec3f centre = 0.5f * (lo + hi);
  const float radius = 0.5f * length(hi - lo);
  const Vec3f view = normalize(Vec3f{-1, -0.8f, -0.6f});
  const float fovy = 0.6f;
  const Vec3f eye = centre - (radius / std::tan(0.5f * fovy) * 1.05f) * view;
  const Vec3f right = normalize(cross(view, Vec3f{0, 0, 1}));
  const Vec3f up = cross(right, view);
  std::vector<unsigned char> pixels(std::size_t(width) * height);
  const float scale = std::tan(0.5f * fovy);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float px = (2 * (float(x) + 0.5f) / float(width) - 1) * scale * float(width) / float(height);
      const float py = (1 - 2 * (float(y) + 0.5f) / float(height)) * scale;
      const Vec3f d = normalize(view + px * right + py * up);
      const Vec3f inv{1 / d.x, 1 / d.y, 1 / d.z};
      float best = std::numeric_limits<float>::infinity();
      Vec3f n;
      for (std::size_t i = 0; i < tubelets.size(); ++i) {
        if (!slab_hit(boxes[i], eye, inv)) continue;
        TubeletHit h;
        if (intersect_tubelet(tubelets[i], eye, d, 0.0f, best, h)) {
          best = h.t;
          n = h.normal;
        }
      }
      float shade = 0.08f;
      if (best < std::numeric_limits<float>::infinity()) shade = 0.15f + 0.85f * std::fabs(dot(normalize(n), d));
      pixels[std::size_t(y) * width + x] = (unsigned char)(std::lround(255 * std::min(shade, 1.0f)));
    }
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << "P5\n" << width << " " << height << "\n255\n";
    out.write(reinterpret_cast<const char*>(pixels.data()), std::streamsize(pixels.size()));
    if (!out) throw std::runtime_error(path + ": cannot write the preview");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot rename the preview into place");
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
  std::string file, preview;
  int width = 320, height = 240;
  TubeletSettings settings;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-shorten") settings.shorten = 0;
    else if (a == "--caps") settings.caps = true;
    else if (a == "--preview" && i + 1 < argc) preview = argv[++i];
    else if (a == "--size" && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%dx%d", &width, &height) != 2 || width < 1 || height < 1 || width > 4096 ||
          height > 4096)
        return usage("--size takes WxH with 1 ≤ W, H ≤ 4096");
    } else if (!a.empty() && a[0] != '-' && file.empty()) file = a;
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
  if (!preview.empty() && !tubelets.empty()) {
    write_preview(tubelets, width, height, preview);
    std::cout << "preview: " << preview << " (" << width << "x" << height << ")\n";
  }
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
