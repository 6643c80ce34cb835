// de-render: renders a .dee file (or a built-in scene) to an image, and benchmarks the renderer
// against Embree's native round curves with the paper's protocol (§5.3).
//
//   de-render FILE.dee -o out.jpg [--elements 1,5,9|all] [--size 1024x768]
//             [--camera fit|px,py,pz,tx,ty,tz,ux,uy,uz,fovy] [--shadows] [--ao N] [--accumulate N]
//             [--no-shorten] [--caps] [--color-by id|length|scalar] [--depth out.exr] [--ids out.exr]
//   de-render --demo helix|torus|straight|population -o out.png ...
//   de-render --bench [FILE.dee | --demo NAME] [--warmup N] [--frames N] [--repeats N] [--json]
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/tools/cli_main.h"
#include "core/geometry/dee_file.h"
#include "core/render/image_format.h"
#include "core/render/image_io.h"
#include "core/render/renderer.h"
#include "core/demo/demo_scenes.h"
#include "core/util/quantile.h"

namespace {

using namespace de;

struct Options {
  std::string file, demo, output, depth, ids, elements = "all", size = "1024x768", camera = "fit";
  std::string color_by = "id", geometry = "tubelets", subsampling = "420";
  bool shadows = false, no_shorten = false, caps = false, bench = false, json = false, no_packets = false;
  int ao = 0, accumulate = 1, quality = 90, warmup = 100, frames = 100, repeats = 10;
  std::uint64_t seed = 0, demo_seed = 1;
};

[[noreturn]] void usage_error(const std::string& what) { throw CLI::ValidationError(what); }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  for (std::string p; std::getline(in, p, sep);) parts.push_back(p);
  return parts;
}

double parse_number(const std::string& s, const std::string& what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    usage_error(what + ": '" + s + "' is not a number");
  }
  if (used != s.size() || !std::isfinite(v)) usage_error(what + ": '" + s + "' is not a finite number");
  return v;
}

void parse_size(const std::string& s, RenderSettings& r) {
  const auto parts = split(s, 'x');
  if (parts.size() != 2) usage_error("--size: expected WxH, got '" + s + "'");
  const double w = parse_number(parts[0], "--size width"), h = parse_number(parts[1], "--size height");
  if (w != std::floor(w) || h != std::floor(h) || w < 1 || h < 1 || w > kMaxImageSide || h > kMaxImageSide)
    usage_error("--size: " + s + " is outside 1x1 to " + std::to_string(kMaxImageSide) + "x" + std::to_string(kMaxImageSide));
  r.width = int(w);
  r.height = int(h);
}

Camera parse_camera(const std::string& s, const Box3f& bounds, float aspect) {
  if (s == "fit") return fit_to_bounds(bounds, aspect);
  const auto parts = split(s, ',');
  if (parts.size() != 10) usage_error("--camera: expected 'fit' or px,py,pz,tx,ty,tz,ux,uy,uz,fovy (10 numbers)");
  float v[10];
  for (int i = 0; i < 10; ++i) v[i] = float(parse_number(parts[i], "--camera"));
  Camera c{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}, v[9]};
  if (const std::string bad = check_camera(c); !bad.empty()) usage_error("--camera: " + bad);
  return c;
}

// The elements to show: loaded one by one from the file (only those asked for), or taken from
// the built-in scene.
std::vector<Element> load_elements(const Options& o) {
  std::vector<Element> out;
  if (!o.demo.empty()) {
    const DataSet d = demo_scene(o.demo, o.demo_seed);
    if (o.elements == "all") return d.elements;
    for (const std::string& id : split(o.elements, ',')) {
      const auto v = std::uint64_t(parse_number(id, "--elements"));
      const auto it = std::find_if(d.elements.begin(), d.elements.end(), [&](const Element& e) { return e.id == v; });
      if (it == d.elements.end()) usage_error("--elements: no element with id " + id + " in the scene");
      out.push_back(*it);
    }
    return out;
  }
  DeeReader reader(o.file);
  if (o.elements == "all") {
    for (std::size_t i = 0; i < reader.index().size(); ++i) out.push_back(reader.load(i));
    return out;
  }
  for (const std::string& id : split(o.elements, ',')) {
    const double v = parse_number(id, "--elements");
    const auto pos = reader.find(std::uint64_t(v));
    if (v < 0 || v != std::floor(v) || !pos) usage_error("--elements: no element with id " + id + " in " + o.file);
    out.push_back(reader.load(*pos));
  }
  return out;
}

std::vector<const Element*> pointers(const std::vector<Element>& v) {
  std::vector<const Element*> p;
  for (const Element& e : v) p.push_back(&e);
  return p;
}

TubeletSettings tubelet_settings(const Options& o) {
  TubeletSettings t;
  if (o.no_shorten) t.shorten = 0;
  t.caps = o.caps;
  return t;
}

RenderSettings render_settings(const Options& o) {
  RenderSettings r;
  parse_size(o.size, r);
  r.shadows = o.shadows;
  r.ao_samples = o.ao;
  const std::optional<ColorBy> by = parse_color_by(o.color_by);
  if (!by) usage_error("--color-by: expected id, length or scalar, got '" + o.color_by + "'");
  r.color_by = *by;
  r.seed = o.seed;
  r.packets = !o.no_packets;
  if (const std::string bad = check_settings(r); !bad.empty()) usage_error(bad);
  return r;
}

int render(const Options& o) {
  if (o.output.empty()) usage_error("-o OUT is required (the format follows the extension)");
  if (const std::string bad = check_image_path(o.output); !bad.empty()) usage_error("-o: " + bad);
  // Every output is checked before any is written, so a bad one leaves no other behind.
  for (const auto& [flag, path] : {std::pair{"--depth", &o.depth}, std::pair{"--ids", &o.ids}})
    if (!path->empty() && format_of_path(*path) != ImageFormat::exr)
      usage_error(std::string(flag) + ": '" + *path + "' must be an .exr file");
  if (o.accumulate < 1 || o.accumulate > 4096) usage_error("--accumulate must be 1..4096");
  const RenderSettings settings = render_settings(o);
  const std::vector<Element> elements = load_elements(o);
  EmbreeDevice device;
  const RenderScene scene(device, pointers(elements), tubelet_settings(o),
                          o.geometry == "curves" ? GeometryKind::round_curves : GeometryKind::tubelets);
  const Camera camera = parse_camera(o.camera, scene.bounds(), float(settings.width) / float(settings.height));
  Framebuffer fb(settings.width, settings.height);
  RayCounts total;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < o.accumulate; ++f) {
    total += render_frame(scene, camera, settings, fb);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  JpegOptions jpeg;
  jpeg.quality = o.quality;
  jpeg.subsampling = o.subsampling == "444" ? ChromaSubsampling::s444
                     : o.subsampling == "422" ? ChromaSubsampling::s422 : ChromaSubsampling::s420;
  if (format_of_path(o.output) == ImageFormat::exr) write_linear_exr(o.output, fb.width(), fb.height(), fb.rgb());
  else write_image(o.output, {fb.width(), fb.height(), fb.rgb8()}, jpeg);
  if (!o.depth.empty()) write_depth_exr(o.depth, fb.width(), fb.height(), fb.depth());
  if (!o.ids.empty()) {
    std::vector<std::uint32_t> ids(fb.element().size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const std::uint32_t p = fb.element()[i];
      const std::uint64_t id = p == kNoElement ? kNoElement : scene.elements()[p].id;
      if (id > kNoElement) throw std::runtime_error("--ids: element id " + std::to_string(id) + " does not fit 32 bits");
      ids[i] = std::uint32_t(id);
    }
    write_id_exr(o.ids, fb.width(), fb.height(), ids, fb.segment());
  }
  std::cout << o.output << ": " << settings.width << "x" << settings.height << ", " << elements.size() << " elements, "
            << scene.primitive_count() << (o.geometry == "curves" ? " curve segments" : " tubelets") << ", "
            << o.accumulate << " frame(s) in " << ms << " ms; rays: " << total.primary << " primary, " << total.shadow
            << " shadow, " << total.ao << " ao\n";
  return 0;
}

// One timed run of the paper's protocol on a scene: the mean ms per frame of a full orbit.
double orbit_ms_per_frame(const RenderScene& scene, const Camera& start, const RenderSettings& s, int frames,
                          Framebuffer& fb, RayCounts& counts) {
  counts = {};
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) {
    fb.reset();  // no accumulation: every frame is a first frame
    counts += render_frame(scene, orbit(start, 2 * std::numbers::pi_v<float> * float(f) / float(frames)), s, fb);
  }
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / frames;
}

int bench(const Options& o) {
  if (o.warmup < 0 || o.frames < 1 || o.repeats < 1) usage_error("--warmup >= 0, --frames >= 1 and --repeats >= 1");
  Options p = o;
  p.shadows = true;  // the paper's protocol: shadows, one AO sample, no accumulation
  p.ao = 1;
  const RenderSettings settings = render_settings(p);
  const std::vector<Element> elements = load_elements(o);
  EmbreeDevice device;
  const TubeletSettings ts = tubelet_settings(o);
  const RenderScene tubes(device, pointers(elements), ts, GeometryKind::tubelets);
  const RenderScene curves(device, pointers(elements), ts, GeometryKind::round_curves);
  const float aspect = float(settings.width) / float(settings.height);
  // Both scenes are seen by the same camera (fitted to the tubelets' bounds) and the same rays.
  const Camera start = fit_to_bounds(tubes.bounds(), aspect);
  Framebuffer fb(settings.width, settings.height);
  RayCounts tube_rays, curve_rays, scratch;
  for (int i = 0; i < o.warmup; ++i) {
    orbit_ms_per_frame(tubes, orbit(start, float(i)), settings, 1, fb, scratch);
    orbit_ms_per_frame(curves, orbit(start, float(i)), settings, 1, fb, scratch);
  }
  std::vector<double> tube_ms, curve_ms;
  for (int r = 0; r < o.repeats; ++r) {  // interleaved, so both see the same machine state
    tube_ms.push_back(orbit_ms_per_frame(tubes, start, settings, o.frames, fb, tube_rays));
    curve_ms.push_back(orbit_ms_per_frame(curves, start, settings, o.frames, fb, curve_rays));
  }
  const int cores = tbb::info::default_concurrency();
  const double tm = median(tube_ms), cm = median(curve_ms);
  const std::string scene_name = o.demo.empty() ? o.file : o.demo;
  auto per_frame = [&](const RayCounts& c) {
    return nlohmann::json{{"primary", c.primary / o.frames}, {"shadow", c.shadow / o.frames}, {"ao", c.ao / o.frames}};
  };
  nlohmann::json out{{"scene", scene_name},
                     {"elements", elements.size()},
                     {"size", {settings.width, settings.height}},
                     {"shadows", true},
                     {"ao_samples", 1},
                     {"warmup", o.warmup},
                     {"frames", o.frames},
                     {"repeats", o.repeats},
                     {"cores", cores},
                     {"tubelets",
                      {{"primitives", tubes.primitive_count()},
                       {"ms_per_frame_median", tm},
                       {"ms_per_frame_repeats", tube_ms},
                       {"core_ms_per_frame", tm * cores},
                       {"rays_per_frame", per_frame(tube_rays)}}},
                     {"round_curves",
                      {{"primitives", curves.primitive_count()},
                       {"ms_per_frame_median", cm},
                       {"ms_per_frame_repeats", curve_ms},
                       {"core_ms_per_frame", cm * cores},
                       {"rays_per_frame", per_frame(curve_rays)}}},
                     {"ratio_tubelets_to_curves", tm / cm}};
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("de-render --bench: %s, %zu elements, %dx%d, shadows, 1 AO sample, %d warm-up, %d-frame orbit x %d, %d cores\n",
                scene_name.c_str(), elements.size(), settings.width, settings.height, o.warmup, o.frames, o.repeats, cores);
    std::printf("  tubelets     (%7zu prims): median %8.2f ms/frame = %8.1f core-ms\n", tubes.primitive_count(), tm, tm * cores);
    std::printf("  round curves (%7zu prims): median %8.2f ms/frame = %8.1f core-ms\n", curves.primitive_count(), cm, cm * cores);
    std::printf("  ratio tubelets / round curves: %.2f\n", tm / cm);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"Render dissipation-element approximations (.dee) as elliptic tubelets", "de-render"};
  app.add_option("file", o.file, "a .dee file");
  app.add_option("--demo", o.demo, "a built-in scene instead of a file")->check(CLI::IsMember(demo_scene_names()));
  app.add_option("--demo-seed", o.demo_seed, "seed of the built-in population");
  app.add_option("-o,--output", o.output, "output image (.jpg, .png, .tif, .exr)");
  app.add_option("--elements", o.elements, "element ids, comma separated, or 'all'");
  app.add_option("--size", o.size, "image size WxH");
  app.add_option("--camera", o.camera, "'fit' or px,py,pz,tx,ty,tz,ux,uy,uz,fovy");
  app.add_flag("--shadows", o.shadows, "hard shadows from the directional light");
  app.add_option("--ao", o.ao, "ambient-occlusion samples per pixel and frame");
  app.add_option("--accumulate", o.accumulate, "frames to accumulate");
  app.add_flag("--no-shorten", o.no_shorten, "do not shorten tubelets (epsilon = 0)");
  app.add_flag("--caps", o.caps, "close tubelet ends with caps");
  app.add_option("--color-by", o.color_by, "id, length or scalar");
  app.add_option("--depth", o.depth, "write the depth buffer (.exr)");
  app.add_option("--ids", o.ids, "write the element-id buffer (.exr)");
  app.add_option("--quality", o.quality, "JPEG quality 1..100")->check(CLI::Range(1, 100));
  app.add_option("--subsampling", o.subsampling, "JPEG chroma subsampling")->check(CLI::IsMember({"444", "422", "420"}));
  app.add_option("--seed", o.seed, "random seed (AO, jitter)");
  app.add_option("--geometry", o.geometry, "tubelets, or Embree's round curves for comparison")
      ->check(CLI::IsMember({"tubelets", "curves"}));
  app.add_flag("--no-packets", o.no_packets, "trace primary rays one by one");
  app.add_flag("--bench", o.bench, "benchmark with the paper's protocol against Embree's round curves");
  app.add_option("--warmup", o.warmup, "bench: warm-up frames");
  app.add_option("--frames", o.frames, "bench: frames per orbit");
  app.add_option("--repeats", o.repeats, "bench: orbits");
  app.add_flag("--json", o.json, "bench: one JSON object");
  return run_cli(app, argc, argv, "de-render FILE.dee|--demo NAME -o OUT [options]", [&] {
    if (o.file.empty() == o.demo.empty()) usage_error("give either a .dee FILE or --demo NAME");
    return o.bench ? bench(o) : render(o);
  });
}
