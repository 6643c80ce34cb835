// de-render: renders a .dee file (or a built-in scene) to an image, and benchmarks the renderer
// against Embree's native round curves with the paper's protocol (§5.3).
//
//   de-render FILE.dee -o out.jpg [--elements 1,5,9|all] [--size 1024x768]
//             [--camera fit|px,py,pz,tx,ty,tz,ux,uy,uz,fovy] [--shadows] [--ao N] [--accumulate N]
//             [--joints gap|miter|round] [--open-ends] [--color-by id|length|scalar|sigma|eccentricity|curvature]
//             [--depth out.exr] [--ids out.exr]
//   de-render --demo helix|torus|straight|population -o out.png ...
//   de-render --bench [FILE.dee | --demo NAME] [--joints MODE|all] [--leaf-tubelets N,N] [--warmup N] [--frames N]
//             [--repeats N] [--plain] [--json]
#include <sys/resource.h>
#include <tbb/info.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/demo/demo_scenes.h"
#include "core/geometry/dee_file.h"
#include "core/render/image_format.h"
#include "core/render/image_io.h"
#include "core/render/renderer.h"
#include "core/tools/cli_main.h"
#include "core/util/quantile.h"

namespace {

using namespace de;

struct Options {
  std::string file, demo, output, depth, ids, elements = "all", size = "1024x768", camera = "fit";
  std::string color_by = "id", geometry = "tubelets", subsampling = "420", joints{joint_mode_name(kDefaultJoints)};
  bool shadows = false, open_ends = false, bench = false, json = false, no_packets = false, plain = false;
  int ao = 0, accumulate = 1, quality = 90, warmup = 100, frames = 100, repeats = 10;
  std::string build_quality = "high";
  std::vector<unsigned> leaf_tubelets{kDefaultLeafTubelets};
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

Camera parse_camera(const std::string& s, const Box3d& bounds, double aspect) {
  if (s == "fit") return fit_to_bounds(bounds, aspect);
  const auto parts = split(s, ',');
  if (parts.size() != 10) usage_error("--camera: expected 'fit' or px,py,pz,tx,ty,tz,ux,uy,uz,fovy (10 numbers)");
  double v[10];
  for (int i = 0; i < 10; ++i) v[i] = parse_number(parts[i], "--camera");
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
    for (const std::uint64_t id : parse_element_ids(o.elements, "--elements")) {
      const auto it = std::find_if(d.elements.begin(), d.elements.end(), [&](const Element& e) { return e.id == id; });
      if (it == d.elements.end()) usage_error("--elements: no element with id " + std::to_string(id) + " in the scene");
      out.push_back(*it);
    }
    return out;
  }
  DeeReader reader(o.file);
  if (o.elements == "all") {
    for (std::size_t i = 0; i < reader.index().size(); ++i) out.push_back(reader.load(i));
    return out;
  }
  for (const std::uint64_t id : parse_element_ids(o.elements, "--elements")) {
    const auto pos = reader.find(id);
    if (!pos) usage_error("--elements: no element with id " + std::to_string(id) + " in " + o.file);
    out.push_back(reader.load(*pos));
  }
  return out;
}

std::vector<const Element*> pointers(const std::vector<Element>& v) {
  std::vector<const Element*> p;
  for (const Element& e : v) p.push_back(&e);
  return p;
}

SceneBuild scene_build(const Options& o) {
  SceneBuild b;
  b.quality = o.build_quality == "low"      ? RTC_BUILD_QUALITY_LOW
              : o.build_quality == "medium" ? RTC_BUILD_QUALITY_MEDIUM
                                            : RTC_BUILD_QUALITY_HIGH;
  b.leaf_tubelets = o.leaf_tubelets.front();
  return b;
}

TubeletSettings tubelet_settings(const Options& o, JointMode joints) {
  TubeletSettings t;
  t.joints = joints;
  t.closed_ends = !o.open_ends;
  return t;
}

// The joint modes --joints names: one, or all of them (the benchmark compares them).
std::vector<JointMode> joint_modes(const Options& o) {
  if (o.joints == "all") return {JointMode::gap, JointMode::miter, JointMode::round};
  const auto m = parse_joint_mode(o.joints);
  if (!m) usage_error("--joints: '" + o.joints + "' is not " + std::string(kJointModeNames) + (o.bench ? " or all" : ""));
  return {*m};
}

// "id, length, ..." from the one list of names.
std::string color_by_choices() {
  std::string out;
  for (const ColorByName& n : color_by_names()) out += (out.empty() ? "" : ", ") + std::string(n.name);
  return out;
}

RenderSettings render_settings(const Options& o) {
  RenderSettings r;
  parse_size(o.size, r);
  r.shadows = o.shadows;
  r.ao_samples = o.ao;
  const std::optional<ColorBy> by = parse_color_by(o.color_by);
  if (!by) usage_error("--color-by: expected one of " + color_by_choices() + ", got '" + o.color_by + "'");
  r.color_by = *by;
  r.seed = o.seed;
  r.packets = !o.no_packets;
  if (const std::string bad = check_settings(r); !bad.empty()) usage_error(bad);
  return r;
}

int render(const Options& o) {
  if (o.plain || o.json) usage_error(std::string(o.plain ? "--plain" : "--json") + " is for --bench");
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
  const std::vector<JointMode> modes = joint_modes(o);
  if (modes.size() != 1) usage_error("--joints all is for --bench; name one of " + std::string(kJointModeNames));
  if (o.leaf_tubelets.size() != 1) usage_error("several --leaf-tubelets are for --bench; name one");
  const RenderScene scene(device, pointers(elements), tubelet_settings(o, modes.front()),
                          o.geometry == "curves" ? GeometryKind::round_curves : GeometryKind::tubelets, RTC_SCENE_FLAG_NONE,
                          scene_build(o));
  const Camera camera = parse_camera(o.camera, scene.bounds(), double(settings.width) / double(settings.height));
  Framebuffer fb(settings.width, settings.height);
  RayCounts total;
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < o.accumulate; ++f) {
    total += render_frame(scene, camera, settings, fb);
  }
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  JpegOptions jpeg;
  jpeg.quality = o.quality;
  jpeg.subsampling = o.subsampling == "444"   ? ChromaSubsampling::s444
                     : o.subsampling == "422" ? ChromaSubsampling::s422
                                              : ChromaSubsampling::s420;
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
            << scene.primitive_count() << (o.geometry == "curves" ? " curve segments" : " tubelets") << ", " << o.accumulate
            << " frame(s) in " << ms << " ms; rays: " << total.primary << " primary, " << total.shadow << " shadow, " << total.ao
            << " ao\n";
  return 0;
}

// The process's peak resident memory so far (every scene of the benchmark at once).
std::int64_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::int64_t(u.ru_maxrss) * 1024;  // Linux reports KiB
}

// One timed run of the paper's protocol on a scene: the mean ms per frame of a full orbit.
double orbit_ms_per_frame(const RenderScene& scene, const Camera& start, const RenderSettings& s, int frames, Framebuffer& fb,
                          RayCounts& counts) {
  counts = {};
  const auto t0 = std::chrono::steady_clock::now();
  for (int f = 0; f < frames; ++f) {
    fb.reset();  // no accumulation: every frame is a first frame
    counts += render_frame(scene, orbit(start, 2 * std::numbers::pi * double(f) / double(frames)), s, fb);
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
  const std::vector<JointMode> modes = joint_modes(o);
  EmbreeDevice device;
  // One tubelet scene per joint mode, then the native curves (which share only the radius floor).
  struct Contender {
    std::string name;
    std::unique_ptr<RenderScene> scene;
    double build_ms = 0;
    std::int64_t bytes = 0;            // Embree's (BVH, buffers) and ours (tubelets, leaves, chain rejects)
    std::vector<double> ms, plain_ms;  // per orbit: the paper's protocol, and without shadows and AO
    RayCounts rays;
    unsigned leaf_tubelets = 0;
    double kernel_calls_per_hit = 0;
    double exact_share = 0;  // of the kernel calls, those step 0's float test left to the double kernel
    // Per ray of each kind: leaf callbacks and kernel calls.
    std::array<double, 3> callbacks_per_ray{}, kernel_calls_per_ray{};
  };
  std::vector<Contender> all;
  auto add = [&](std::string name, JointMode m, GeometryKind kind, unsigned leaf_tubelets) {
    SceneBuild build = scene_build(o);
    build.leaf_tubelets = leaf_tubelets;
    const std::int64_t before = device.bytes_in_use();
    const auto t0 = std::chrono::steady_clock::now();
    auto scene =
        std::make_unique<RenderScene>(device, pointers(elements), tubelet_settings(o, m), kind, RTC_SCENE_FLAG_NONE, build);
    const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const std::int64_t bytes = device.bytes_in_use() - before + std::int64_t(scene->tubelet_bytes());
    all.push_back({std::move(name), std::move(scene), build_ms, bytes, {}, {}, {}, leaf_tubelets, 0, 0, {}, {}});
  };
  // One tubelet scene per joint mode and leaf size (named "miter", or "miter/leaf8" when several
  // leaf sizes are compared), then the native curves.
  for (const JointMode m : modes)
    for (const unsigned leaf : o.leaf_tubelets)
      add(std::string(joint_mode_name(m)) + (o.leaf_tubelets.size() > 1 ? "/leaf" + std::to_string(leaf) : ""), m,
          GeometryKind::tubelets, leaf);
  add("round_curves", modes.front(), GeometryKind::round_curves, o.leaf_tubelets.front());
  const double aspect = double(settings.width) / double(settings.height);
  // Every scene is seen by the same camera (fitted to the first tubelet scene's bounds) and the same rays.
  const Camera start = fit_to_bounds(all.front().scene->bounds(), aspect);
  Framebuffer fb(settings.width, settings.height);
  RayCounts scratch;
  for (int i = 0; i < o.warmup; ++i)
    for (Contender& c : all) orbit_ms_per_frame(*c.scene, orbit(start, double(i)), settings, 1, fb, scratch);
  RenderSettings plain = settings;  // primary rays only
  plain.shadows = false;
  plain.ao_samples = 0;
  for (int r = 0; r < o.repeats; ++r)  // interleaved, so all see the same machine state
    for (Contender& c : all) {
      c.ms.push_back(orbit_ms_per_frame(*c.scene, start, settings, o.frames, fb, c.rays));
      if (o.plain) c.plain_ms.push_back(orbit_ms_per_frame(*c.scene, start, plain, o.frames, fb, scratch));
    }
  // Kernel calls per primary hit, counted in one more orbit outside the timed ones (all rays:
  // primary, shadow and AO); then per ray kind, from orbits with primary rays only, with
  // shadows and with AO (the primary rays are the same in each, so the differences are the
  // shadow and AO rays' own).
  for (Contender& c : all) {
    if (c.scene->kind() != GeometryKind::tubelets) continue;
    auto counted_orbit = [&](const RenderSettings& rs, RayCounts& counted) {
      c.scene->reset_kernel_calls();
      c.scene->count_kernel_calls(true);
      orbit_ms_per_frame(*c.scene, start, rs, o.frames, fb, counted);
      c.scene->count_kernel_calls(false);
      return c.scene->kernel_calls();
    };
    RayCounts counted;
    const TubeletGeometry::KernelCalls calls = counted_orbit(settings, counted);
    c.kernel_calls_per_hit = counted.hits ? double(calls.tested) / double(counted.hits) : 0;
    c.exact_share = calls.tested ? double(calls.exact) / double(calls.tested) : 0;
    RenderSettings with_shadows = settings, with_ao = settings;
    with_ao.shadows = false;
    with_shadows.ao_samples = 0;
    RayCounts rp, rs, ra;
    const TubeletGeometry::KernelCalls p0 = counted_orbit(plain, rp), s0 = counted_orbit(with_shadows, rs),
                                       a0 = counted_orbit(with_ao, ra);
    auto per = [](double count, std::uint64_t rays) { return rays ? count / double(rays) : 0.0; };
    c.callbacks_per_ray = {per(double(p0.callbacks), rp.primary), per(double(s0.callbacks) - double(p0.callbacks), rs.shadow),
                           per(double(a0.callbacks) - double(p0.callbacks), ra.ao)};
    c.kernel_calls_per_ray = {per(double(p0.tested), rp.primary), per(double(s0.tested) - double(p0.tested), rs.shadow),
                              per(double(a0.tested) - double(p0.tested), ra.ao)};
  }
  const int cores = tbb::info::default_concurrency();
  const std::string scene_name = o.demo.empty() ? o.file : o.demo;
  auto entry = [&](const Contender& c) {
    const double m = median(c.ms);
    nlohmann::json j{
        {"primitives", c.scene->primitive_count()},
        {"build_ms", c.build_ms},
        {"bytes", c.bytes},
        {"bytes_per_primitive", c.scene->primitive_count() ? double(c.bytes) / double(c.scene->primitive_count()) : 0.0},
        {"ms_per_frame_median", m},
        {"ms_per_frame_repeats", c.ms},
        {"core_ms_per_frame", m * cores},
        {"rays_per_frame",
         {{"primary", c.rays.primary / o.frames},
          {"primary_hits", c.rays.hits / o.frames},
          {"shadow", c.rays.shadow / o.frames},
          {"ao", c.rays.ao / o.frames}}}};
    if (o.plain) {
      j["plain_ms_per_frame_median"] = median(c.plain_ms);
      j["plain_ms_per_frame_repeats"] = c.plain_ms;
    }
    if (c.scene->kind() == GeometryKind::tubelets) {
      j["kernel_calls_per_hit_pixel"] = c.kernel_calls_per_hit;
      j["float_fallback_share"] = c.exact_share;
      j["leaf_tubelets"] = c.leaf_tubelets;
      j["leaves"] = c.scene->leaf_count();
      const auto kinds = [](const std::array<double, 3>& v) {
        return nlohmann::json{{"primary", v[0]}, {"shadow", v[1]}, {"ao", v[2]}};
      };
      j["callbacks_per_ray"] = kinds(c.callbacks_per_ray);
      j["kernel_calls_per_ray"] = kinds(c.kernel_calls_per_ray);
    }
    return j;
  };
  const Contender& tubes = all.front();
  const double cm = median(all.back().ms);
  nlohmann::json out{{"scene", scene_name},
                     {"elements", elements.size()},
                     {"size", {settings.width, settings.height}},
                     {"shadows", true},
                     {"ao_samples", 1},
                     {"warmup", o.warmup},
                     {"frames", o.frames},
                     {"repeats", o.repeats},
                     {"cores", cores},
                     {"build_quality", o.build_quality},
                     {"joints", joint_mode_name(modes.front())},
                     {"leaf_tubelets", o.leaf_tubelets.front()},
                     {"tubelets", entry(tubes)},
                     {"round_curves", entry(all.back())},
                     {"ratio_tubelets_to_curves", median(tubes.ms) / cm},
                     {"plain", o.plain},
                     {"peak_rss_bytes", peak_rss_bytes()}};
  const double plain_cm = o.plain ? median(all.back().plain_ms) : 0;
  if (o.plain) out["plain_ratio_tubelets_to_curves"] = median(tubes.plain_ms) / plain_cm;
  if (all.size() > 2) {
    // Each tubelet scene (joint mode, leaf size) beside the others, same run, same rays; the
    // first is the one "tubelets" gives (gap, the paper's, with --joints all).
    nlohmann::json variants = nlohmann::json::object();
    const double first_ms = median(all.front().ms);
    for (std::size_t i = 0; i + 1 < all.size(); ++i) {
      nlohmann::json e = entry(all[i]);
      e["ratio_to_first"] = median(all[i].ms) / first_ms;
      e["ratio_to_curves"] = median(all[i].ms) / cm;
      if (o.plain) e["plain_ratio_to_curves"] = median(all[i].plain_ms) / plain_cm;
      variants[all[i].name] = e;
    }
    out["first_variant"] = all.front().name;
    out["variants"] = variants;
  }
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("de-render --bench: %s, %zu elements, %dx%d, shadows, 1 AO sample, %d warm-up, %d-frame orbit x %d, %d cores\n",
                scene_name.c_str(), elements.size(), settings.width, settings.height, o.warmup, o.frames, o.repeats, cores);
    for (const Contender& c : all) {
      const double m = median(c.ms);
      const std::string label = c.name == "round_curves" ? "round curves" : "tubelets " + c.name;
      std::printf("  %-16s (%7zu prims): median %8.2f ms/frame = %8.1f core-ms, ratio to curves %.2f; build %.1f ms, %.0f B/prim",
                  label.c_str(), c.scene->primitive_count(), m, m * cores, m / cm, c.build_ms,
                  double(c.bytes) / double(std::max<std::size_t>(1, c.scene->primitive_count())));
      if (c.scene->kind() == GeometryKind::tubelets)
        std::printf(
            ", %.2f kernel calls per hit pixel (%.0f%% past the float test); per primary / shadow / AO ray: "
            "%.2f / %.2f / %.2f callbacks, %.2f / %.2f / %.2f kernel calls",
            c.kernel_calls_per_hit, 100 * c.exact_share, c.callbacks_per_ray[0], c.callbacks_per_ray[1], c.callbacks_per_ray[2],
            c.kernel_calls_per_ray[0], c.kernel_calls_per_ray[1], c.kernel_calls_per_ray[2]);
      if (o.plain)
        std::printf("; without shadows and AO: median %.2f ms/frame, ratio to curves %.2f", median(c.plain_ms),
                    median(c.plain_ms) / plain_cm);
      std::printf("\n");
    }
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
  app.add_option("--joints", o.joints, "how tubelets join: gap (the paper's), miter or round; --bench: also all");
  app.add_flag("--open-ends", o.open_ends, "leave element ends (gap: every segment's ends) open");
  app.add_option("--color-by", o.color_by, color_by_choices());
  app.add_option("--depth", o.depth, "write the depth buffer (.exr)");
  app.add_option("--ids", o.ids, "write the element-id buffer (.exr)");
  app.add_option("--quality", o.quality, "JPEG quality 1..100")->check(CLI::Range(1, 100));
  app.add_option("--subsampling", o.subsampling, "JPEG chroma subsampling")->check(CLI::IsMember({"444", "422", "420"}));
  app.add_option("--seed", o.seed, "random seed (AO, jitter)");
  app.add_option("--geometry", o.geometry, "tubelets, or Embree's round curves for comparison")
      ->check(CLI::IsMember({"tubelets", "curves"}));
  app.add_flag("--no-packets", o.no_packets, "trace primary rays one by one");
  app.add_option("--build-quality", o.build_quality, "BVH build: high (better tree), medium or low (faster build)")
      ->check(CLI::IsMember({"low", "medium", "high"}));
  app.add_option("--leaf-tubelets", o.leaf_tubelets,
                 "consecutive tubelets of an element per Embree primitive (bench: several, comma separated)")
      ->delimiter(',')
      ->check(CLI::Range(1u, kMaxLeafTubelets));
  app.add_flag("--bench", o.bench, "benchmark with the paper's protocol against Embree's round curves");
  app.add_option("--warmup", o.warmup, "bench: warm-up frames");
  app.add_option("--frames", o.frames, "bench: frames per orbit");
  app.add_option("--repeats", o.repeats, "bench: orbits");
  app.add_flag("--json", o.json, "bench: one JSON object");
  app.add_flag("--plain", o.plain, "bench: also time each orbit without shadows and AO (primary rays only)");
  return run_cli(app, argc, argv, "de-render FILE.dee|--demo NAME -o OUT [options]", [&] {
    if (o.file.empty() == o.demo.empty()) usage_error("give either a .dee FILE or --demo NAME");
    check_distinct_files({{"the .dee file", o.file}, {"-o", o.output}, {"--depth", o.depth}, {"--ids", o.ids}});
    return o.bench ? bench(o) : render(o);
  });
}
