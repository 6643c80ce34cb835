// The renderer: rays traced only as the settings ask, determinism, scenes holding only the
// requested elements, agreement with Embree's own round curves, and reference images.
#include "core/render/renderer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <set>
#include <tuple>

#include "core/demo/demo_scenes.h"
#include "core/render/image_io.h"
#include "core/render/primary_ray.h"
#include "tests/unit/support/render_test_support.h"

namespace de {
namespace {

std::size_t hit_pixels(const Framebuffer& fb) {
  std::size_t n = 0;
  for (std::uint32_t e : fb.element()) n += e != kNoElement;
  return n;
}

RenderSettings small(int w = 96, int h = 72) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  return s;
}

TEST(Renderer, ShadowsOffAndNoAoTraceOneRayAPixel) {
  const DataSet d = demo_scene("helix");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  const RenderSettings s = small();
  const Camera cam = fit_to_bounds(scene.bounds(), float(s.width) / float(s.height));
  Framebuffer fb(s.width, s.height);
  const RayCounts c = render_frame(scene, cam, s, fb);
  EXPECT_EQ(c.primary, std::uint64_t(s.width) * s.height);
  EXPECT_EQ(c.shadow, 0u);
  EXPECT_EQ(c.ao, 0u);
  EXPECT_EQ(c.total(), std::uint64_t(s.width) * s.height);
  EXPECT_GT(hit_pixels(fb), std::size_t(s.width) * s.height / 10) << "the helix should fill the fitted view";
}

TEST(Renderer, ShadowAndAoRaysOnlyWhereAskedAndCountedExactly) {
  const DataSet d = demo_scene("helix");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  RenderSettings s = small();
  const Camera cam = fit_to_bounds(scene.bounds(), float(s.width) / float(s.height));
  s.shadows = true;
  Framebuffer fb(s.width, s.height);
  const RayCounts with_shadows = render_frame(scene, cam, s, fb);
  const std::size_t hits = hit_pixels(fb);
  EXPECT_GT(with_shadows.shadow, 0u);
  EXPECT_LE(with_shadows.shadow, hits) << "at most one shadow ray per lit hit";
  EXPECT_EQ(with_shadows.ao, 0u);
  s.shadows = false;
  s.ao_samples = 3;
  fb.reset();
  const RayCounts with_ao = render_frame(scene, cam, s, fb);
  EXPECT_EQ(with_ao.ao, 3 * hits);
  EXPECT_EQ(with_ao.shadow, 0u);
}

TEST(Renderer, DeterministicForASeed) {
  const DataSet d = demo_scene("torus");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  RenderSettings s = small();
  s.ao_samples = 2;
  s.shadows = true;
  const Camera cam = fit_to_bounds(scene.bounds(), float(s.width) / float(s.height));
  auto image = [&](std::uint64_t seed, int frames) {
    s.seed = seed;
    Framebuffer fb(s.width, s.height);
    for (int i = 0; i < frames; ++i) render_frame(scene, cam, s, fb);
    return fb.rgb8();
  };
  EXPECT_EQ(image(5, 3), image(5, 3));
  EXPECT_NE(image(5, 3), image(6, 3));
}

TEST(Renderer, PacketsAndSingleRaysGiveTheSameImage) {
  const DataSet d = demo_scene("population");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  RenderSettings s = small(101, 67);  // not a multiple of the packet width
  s.ao_samples = 1;
  s.shadows = true;
  const Camera cam = fit_to_bounds(scene.bounds(), float(s.width) / float(s.height));
  Framebuffer a(s.width, s.height), b(s.width, s.height);
  render_frame(scene, cam, s, a);
  s.packets = false;
  render_frame(scene, cam, s, b);
  EXPECT_EQ(a.rgb8(), b.rgb8());
  EXPECT_EQ(a.element(), b.element());
}

// The benchmark's counters see the kernel calls and the primary hits, and only when asked.
TEST(Renderer, KernelCountersSeeTheCallsAndThePrimaryHits) {
  const DataSet d = demo_scene("population");
  const RenderScene counted(test_device(), pointers(d.elements), {});
  const RenderScene uncounted(test_device(), pointers(d.elements), {});
  RenderSettings s = small(120, 90);
  s.ao_samples = 1;
  s.shadows = true;
  const Camera cam = fit_to_bounds(counted.bounds(), float(s.width) / float(s.height));
  Framebuffer a(s.width, s.height), b(s.width, s.height);
  counted.count_kernel_calls(true);
  const RayCounts rays = render_frame(counted, cam, s, a);
  render_frame(uncounted, cam, s, b);
  EXPECT_EQ(a.element(), b.element());
  EXPECT_EQ(rays.hits, hit_pixels(a));
  const TubeletGeometry::KernelCalls calls = counted.kernel_calls();
  EXPECT_GT(calls.tested, rays.hits);
  EXPECT_GT(calls.exact, rays.hits / 2);           // at least the primary hits pass the float test ...
  EXPECT_LT(calls.exact, calls.tested);            // ... and it rejects some calls
  EXPECT_EQ(uncounted.kernel_calls().tested, 0u);  // not counting
}

TEST(Renderer, AFrameInPartsIsTheSameImage) {
  const DataSet d = demo_scene("population");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  RenderSettings s = small(101, 67);
  s.ao_samples = 2;
  s.shadows = true;
  const Camera cam = fit_to_bounds(scene.bounds(), float(s.width) / float(s.height));
  Framebuffer whole(s.width, s.height), parts(s.width, s.height);
  const RayCounts a = render_frame(scene, cam, s, whole);
  int calls = 0;
  RenderControl control;
  control.between_parts = [&] { ++calls; };
  control.part_rays = 16 * 16 * 4 * 3;  // three tiles a part
  const RayCounts b = render_frame(scene, cam, s, parts, control);
  const int tiles = ((s.width + 15) / 16) * ((s.height + 15) / 16);
  EXPECT_EQ(calls, (tiles + 2) / 3 - 1);  // between parts, not before the first
  EXPECT_EQ(whole.rgb8(), parts.rgb8());
  EXPECT_EQ(a.total(), b.total());
  EXPECT_EQ(parts.frames(), 1);
}

TEST(Renderer, ACancelledFrameStopsAndThrows) {
  const DataSet d = demo_scene("population");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  RenderSettings s = small(256, 256);
  const Camera cam = fit_to_bounds(scene.bounds(), 1.0f);
  Framebuffer fb(s.width, s.height);
  std::atomic<int> polls{0};
  RenderControl control;
  control.cancelled = [&] { return ++polls > 3; };
  EXPECT_THROW(render_frame(scene, cam, s, fb, control), RenderCancelled);
  EXPECT_EQ(fb.frames(), 0);       // not counted as a frame
  EXPECT_LT(polls.load(), 3 + 8);  // stopped within a tile of each thread, not after all 256
}

TEST(Renderer, SceneHoldsOnlyTheRequestedElements) {
  const DataSet d = demo_scene("population");
  const std::vector<const Element*> chosen = {&d.elements[3], &d.elements[50], &d.elements[120]};
  const RenderScene scene(test_device(), chosen, {});
  ASSERT_EQ(scene.elements().size(), 3u);
  std::vector<Tubelet> expected;
  for (std::size_t i = 0; i < chosen.size(); ++i) append_tubelets(*chosen[i], std::uint32_t(i), {}, expected);
  EXPECT_EQ(scene.primitive_count(), expected.size());
  RenderSettings s = small(128, 96);
  Framebuffer fb(s.width, s.height);
  render_frame(scene, fit_to_bounds(scene.bounds(), 4.0f / 3), s, fb);
  std::set<std::uint64_t> seen;
  for (std::uint32_t e : fb.element())
    if (e != kNoElement) seen.insert(scene.elements()[e].id);
  EXPECT_FALSE(seen.empty());
  for (std::uint64_t id : seen) EXPECT_TRUE(id == d.elements[3].id || id == d.elements[50].id || id == d.elements[120].id);
}

TEST(Renderer, ConstantCircularTubeAgreesWithEmbreeRoundCurve) {
  // A long straight tube, shortening and caps off, seen from several sides with its ends outside
  // the view: the tubelets and Embree's round curve (radius √(r1·r2) = r) are the same cylinder.
  std::vector<Element> tube = {straight_tube(1, 400, 2.5, 2.5, 41)};
  TubeletSettings ts;
  ts.joints = JointMode::gap;
  ts.gap_shorten = 0;
  ts.closed_ends = false;
  const RenderScene tubes(test_device(), pointers(tube), ts, GeometryKind::tubelets);
  const RenderScene curves(test_device(), pointers(tube), ts, GeometryKind::round_curves);
  RenderSettings s = small(320, 240);
  std::size_t agree = 0, total = 0, hits = 0;
  for (const Vec3d eye : {Vec3d{200, -30, 5}, Vec3d{210, 20, 25}, Vec3d{190, 8, -30}}) {
    const Camera cam{eye, {200, 0, 0}, {0, 0, 1}, 40};
    Framebuffer a(s.width, s.height), b(s.width, s.height);
    render_frame(tubes, cam, s, a);
    render_frame(curves, cam, s, b);
    for (std::size_t i = 0; i < a.element().size(); ++i) {
      const bool ha = a.element()[i] != kNoElement, hb = b.element()[i] != kNoElement;
      agree += ha == hb;
      hits += ha;
      ++total;
    }
  }
  EXPECT_GT(hits, total / 10);
  EXPECT_GE(double(agree) / double(total), 0.995) << agree << " of " << total << " pixels agree";
  RecordProperty("agreement", std::to_string(double(agree) / double(total)));
}

// Reference images: the built-in scenes rendered with fixed settings, in each joint mode, and
// committed as PNG (tests/unit/reference/SCENE-MODE.png). DE_UPDATE_REFERENCE=1 rewrites them
// (after a deliberate change of the renderer's output).
class ReferenceImage : public ::testing::TestWithParam<std::tuple<std::string, JointMode>> {};

TEST_P(ReferenceImage, MatchesWithinOneLevelMeanAbsoluteError) {
  const auto& [name, joints] = GetParam();
  const DataSet d = demo_scene(name, 1);
  TubeletSettings ts;
  ts.joints = joints;
  const RenderScene scene(test_device(), pointers(d.elements), ts);
  RenderSettings s = small(160, 120);
  s.shadows = true;
  s.ao_samples = 2;
  s.seed = 1;
  const Camera cam = fit_to_bounds(scene.bounds(), double(s.width) / double(s.height));
  Framebuffer fb(s.width, s.height);
  for (int i = 0; i < 2; ++i) render_frame(scene, cam, s, fb);
  const Rgb8Image got{s.width, s.height, fb.rgb8()};
  const std::string path =
      std::string(DE_SOURCE_DIR) + "/tests/unit/reference/" + name + "-" + std::string(joint_mode_name(joints)) + ".png";
  if (std::getenv("DE_UPDATE_REFERENCE")) write_image(path, got);
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing (DE_UPDATE_REFERENCE=1 writes it)";
  const Rgb8Image want = read_image_rgb8(path);
  ASSERT_EQ(want.width, got.width);
  ASSERT_EQ(want.height, got.height);
  double sum = 0;
  for (std::size_t i = 0; i < got.rgb.size(); ++i) sum += std::abs(int(got.rgb[i]) - int(want.rgb[i]));
  const double mae = sum / double(got.rgb.size());
  RecordProperty("mean_absolute_error", std::to_string(mae));
  EXPECT_LE(mae, 1.0) << "mean absolute error per channel, in 8-bit levels";
}

INSTANTIATE_TEST_SUITE_P(BuiltInScenes, ReferenceImage,
                         ::testing::Combine(::testing::Values("straight", "helix", "torus", "population"),
                                            ::testing::Values(JointMode::gap, JointMode::miter, JointMode::round)),
                         [](const auto& info) {
                           return std::get<0>(info.param) + "_" + std::string(joint_mode_name(std::get<1>(info.param)));
                         });

TEST(Renderer, ElementColoursAreStableAcrossSelections) {
  const DataSet d = demo_scene("population");
  const RenderScene all(test_device(), pointers(d.elements), {});
  const RenderScene some(test_device(), {&d.elements[42], &d.elements[7]}, {});
  const ElementPalette a(all, {ColorBy::id}), b(some, {ColorBy::id});
  EXPECT_EQ(b.element(0), a.element(42));
  EXPECT_EQ(b.element(1), a.element(7));
  EXPECT_FALSE(a.element(42) == a.element(7));
  // By value: the colour map spans the scene's range, so the longest element gets the top colour.
  const ElementPalette by_length(all, {ColorBy::length});
  std::size_t longest = 0;
  for (std::size_t i = 0; i < all.elements().size(); ++i)
    if (all.elements()[i].linear_length > all.elements()[longest].linear_length) longest = i;
  for (std::size_t i = 0; i < all.elements().size(); ++i)
    EXPECT_LE(by_length.element(i).z + by_length.element(i).y,
              by_length.element(longest).z + by_length.element(longest).y + 1e-6f);
}

TEST(Renderer, AClipPlaneCutsRaysNotElements) {
  const DataSet d = demo_scene("population", 2);
  const RenderScene scene(test_device(), pointers(d.elements), {});
  RenderSettings s = small();
  s.shadows = true;
  const Camera cam = fit_to_bounds(scene.bounds(), float(s.width) / float(s.height));
  Framebuffer plain(s.width, s.height);
  render_frame(scene, cam, s, plain);
  const Box3d b = scene.bounds();
  const Vec3d centre = 0.5 * (b.lo + b.hi);
  // Keeping a side the whole scene lies on: the same image, bit for bit.
  {
    RenderSettings k = s;
    k.clip = clip_band(b.lo - Vec3d{1, 1, 1}, {1, 0, 0});
    Framebuffer fb(s.width, s.height);
    render_frame(scene, cam, k, fb);
    EXPECT_EQ(fb.rgb(), plain.rgb());
  }
  // Keeping only what lies beyond the scene: background, and no shadow ray.
  {
    RenderSettings k = s;
    k.clip = clip_band(b.hi + Vec3d{1, 1, 1}, {1, 0, 0});
    Framebuffer fb(s.width, s.height);
    const RayCounts c = render_frame(scene, cam, k, fb);
    EXPECT_EQ(hit_pixels(fb), 0u);
    EXPECT_EQ(c.shadow, 0u);
  }
  // Through the middle: every hit on the kept side (the frame's depth along the pixel's ray),
  // the elements cut rather than dropped, and what was cut away casts no shadow.
  RenderSettings k = s;
  k.clip = clip_band(centre, {-1, -0.2, -0.1});  // keeps the far half: the camera looks into the cut
  Framebuffer cut(s.width, s.height);
  render_frame(scene, cam, k, cut);
  EXPECT_GT(hit_pixels(cut), 0u);
  EXPECT_NE(cut.rgb(), plain.rgb());
  const std::vector<float> a = plain.rgb(), c = cut.rgb();
  const CameraRays rays(cam, s.width, s.height, {0, 0, 0});
  std::set<std::uint32_t> cut_open;  // elements with pixels on both sides of the plane unclipped
  int same_surface = 0, brighter = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const std::size_t p = std::size_t(y) * s.width + x;
      const Vec3d dir = normalize(Vec3d(rays.plane_direction(x + 0.5f, y + 0.5f)));
      if (cut.element()[p] != kNoElement) {
        const Vec3d hit = cam.position + double(cut.depth()[p]) * dir;
        EXPECT_GE(k.clip->signed_distance(hit), -1e-3) << x << ", " << y;
      }
      if (plain.element()[p] != kNoElement) {
        const Vec3d hit = cam.position + double(plain.depth()[p]) * dir;
        if (k.clip->signed_distance(hit) < 0 && cut.element()[p] == plain.element()[p]) cut_open.insert(plain.element()[p]);
      }
      if (cut.element()[p] != kNoElement && cut.element()[p] == plain.element()[p] &&
          std::fabs(cut.depth()[p] - plain.depth()[p]) < 1e-4f * plain.depth()[p]) {
        ++same_surface;
        for (int ch = 0; ch < 3; ++ch) EXPECT_GE(c[3 * p + ch], a[3 * p + ch] - 1e-6f) << x << ", " << y;
        brighter += c[3 * p] > a[3 * p] + 1e-4f;
      }
    }
  EXPECT_GT(same_surface, 0);
  EXPECT_FALSE(cut_open.empty()) << "an element crossing the plane shows through its cut";
  EXPECT_GT(brighter, 0) << "some shadow came from the part cut away";
}

TEST(Renderer, ACutElementShowsItsCrossSection) {
  // An elliptic tube along x (semi-axes 3 and 1.5) cut across at x = 20, seen from the cut side
  // down its axis: the cut face is a cap on the plane (every hit at the plane's distance, facing
  // the camera), whose pixels cover the section's area π·r1·r2.
  DataSet d;
  d.elements.push_back(straight_tube(1, 40, 3, 1.5, 5));
  const RenderScene scene(test_device(), pointers(d.elements), {});
  RenderSettings s = small(201, 201);
  s.clip = clip_band({20, 0, 0}, {1, 0, 0});
  Camera cam;
  cam.position = {-30, 0, 0};
  cam.target = {20, 0, 0};
  cam.up = {0, 0, 1};
  cam.fovy_degrees = 12;
  Framebuffer fb(s.width, s.height);
  render_frame(scene, cam, s, fb);
  const CameraRays rays(cam, s.width, s.height, {0, 0, 0});
  const double pixel = 2 * 50 * std::tan(6 * std::numbers::pi / 180) / s.height;  // at the plane, 50 away
  int cap = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const std::size_t p = std::size_t(y) * s.width + x;
      if (fb.element()[p] == kNoElement) continue;
      const Vec3d dir = normalize(Vec3d(rays.plane_direction(x + 0.5f, y + 0.5f)));
      const Vec3d hit = cam.position + double(fb.depth()[p]) * dir;
      EXPECT_NEAR(hit.x, 20, 1e-3) << x << ", " << y << ": on the plane, not the tube's inside";
      ++cap;
    }
  // Pixels at the plane are (1/cos)² larger off the axis: under 0.3% within the section here.
  const double area = cap * pixel * pixel, section = std::numbers::pi * 3 * 1.5;
  RecordProperty("cap_area_relative_error", std::to_string(area / section - 1));
  EXPECT_NEAR(area / section, 1, 0.03);
  // Lit as a face towards the camera: the centre is as bright as ambient plus the light allows.
  const std::vector<float> rgb = fb.rgb();
  const std::size_t centre = std::size_t(100) * s.width + 100;
  EXPECT_GT(rgb[3 * centre] + rgb[3 * centre + 1] + rgb[3 * centre + 2], 0.2f);
}

// Whether a cut ray shows a cut face is whether its first point in the band lies inside an
// element: checked against every tubelet's solid in double, in each joint mode (the inner
// faces between tubelets, and round joints' spheroids, are where deciding by the first wall
// hit went wrong), through a slab whose two planes both cut elements.
TEST(Renderer, CutFacesShowExactlyWhereTheRayStartsInsideAnElement) {
  int all_faces = 0;
  for (const std::string name : {"population", "helix", "torus"}) {
    const DataSet d = demo_scene(name, 2);
    for (const JointMode mode : {JointMode::miter, JointMode::round, JointMode::gap}) {
      TubeletSettings ts;
      ts.joints = mode;
      const RenderScene scene(test_device(), pointers(d.elements), ts);
      const Box3d b = scene.bounds();
      RenderSettings s = small(200, 150);
      s.clip = clip_band(0.5 * (b.lo + b.hi), {0.4, -1, 0.3}, 0.1 * length(b.hi - b.lo));
      Camera cam = fit_to_bounds(b, float(s.width) / float(s.height));
      cam.position = cam.target + 0.6 * (cam.position - cam.target);
      Framebuffer fb(s.width, s.height);
      render_frame(scene, cam, s, fb);
      const CameraRays rays(cam, s.width, s.height, scene.origin());
      const PlaneBand band = s.clip->shifted(scene.origin());
      const std::string what = name + " " + std::string(joint_mode_name(mode));
      std::vector<Box3f> boxes;
      for (const Tubelet& tb : scene.tubelets()) boxes.push_back(tubelet_bounds(tb));
      int faces = 0;
      for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
          const std::size_t p = std::size_t(y) * s.width + x;
          const Vec3f d_f = rays.plane_direction(x + 0.5f, y + 0.5f);
          float tnear = 0, tfar = std::numeric_limits<float>::infinity();
          if (!clip_ray(tnear, tfar, rays.origin(), d_f, band) || !(tnear > 0)) continue;
          const Vec3d start = Vec3d(rays.origin()) + double(tnear) * Vec3d(d_f);
          std::uint32_t holder = kNoElement;
          for (std::size_t i = 0; i < boxes.size(); ++i) {
            const Box3f& box = boxes[i];
            if (start.x < box.lo.x || start.y < box.lo.y || start.z < box.lo.z || start.x > box.hi.x || start.y > box.hi.y ||
                start.z > box.hi.z || !tubelet_contains(scene.tubelets()[i], start))
              continue;
            holder = scene.tubelets()[i].element;
            break;  // tubelets are in element order: the lowest index holds it
          }
          const float at_plane = tnear * length(d_f);
          if (holder != kNoElement) {
            ++faces;
            EXPECT_EQ(fb.element()[p], holder) << what << " pixel " << x << ", " << y;
            EXPECT_NEAR(fb.depth()[p], at_plane, 1e-6f * at_plane) << what << " pixel " << x << ", " << y;
          } else if (fb.element()[p] != kNoElement) {
            EXPECT_GT(fb.depth()[p], at_plane * (1 - 1e-6f)) << what << " pixel " << x << ", " << y;
          }
        }
      EXPECT_GT(faces, 5) << what << ": the slab cuts through elements";
      all_faces += faces;
    }
  }
  EXPECT_GT(all_faces, 300);
}

// Embree picks its traversal by the CPU (SSE, AVX2, AVX-512: BVH widths, packet widths, the
// order it visits boxes in); what a frame shows may not depend on it, nor on whether primary
// rays go as packets or one by one. Each ISA this CPU runs, in one process, through a clipping
// plane and a slab: the same element, sample pair and depth at every pixel.
TEST(Renderer, EveryIsaAndPacketWidthGivesTheSameFirstFrame) {
  std::vector<std::string> isas{"sse4.2"};
  if (__builtin_cpu_supports("avx2")) isas.push_back("avx2");
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512cd") &&
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl"))
    isas.push_back("avx512");
  const DataSet d = demo_scene("population", 2);
  for (const bool slab : {false, true}) {
    std::optional<Framebuffer> first;
    std::string first_name;
    for (const std::string& isa : isas) {
      const EmbreeDevice device("isa=" + isa);
      const RenderScene scene(device, pointers(d.elements), {});
      const Box3d b = scene.bounds();
      const Vec3d centre = 0.5 * (b.lo + b.hi);
      for (const bool packets : {true, false}) {
        RenderSettings s = small(96, 64);
        s.packets = packets;
        s.clip = slab ? clip_band(centre, {1, 0.5, 0}, 6) : clip_band(centre, {0.3, -1, 0.2});
        Framebuffer fb(s.width, s.height);
        render_frame(scene, fit_to_bounds(b, 1.5), s, fb);
        const std::string name = isa + (packets ? " packets" : " single rays") + (slab ? ", slab" : ", plane");
        if (!first) {
          first.emplace(std::move(fb));
          first_name = name;
          continue;
        }
        EXPECT_EQ(fb.element(), first->element()) << name << " against " << first_name;
        EXPECT_EQ(fb.segment(), first->segment()) << name << " against " << first_name;
        EXPECT_EQ(fb.depth(), first->depth()) << name << " against " << first_name;
      }
    }
  }
}

// The colour along an element follows the position between its samples, also where a sample
// pair is cut into several tubelets (each once coloured from its own start to its end).
TEST(Renderer, ColourAlongAnElementIsContinuousAcrossSubdividedPairs) {
  DataSet d;
  d.elements.push_back(straight_tube(1, 40, 1, 1, 2));
  d.elements[0].samples[1].r1 = d.elements[0].samples[1].r2 = 6;  // the radius grows: subdivided
  const RenderScene scene(test_device(), pointers(d.elements), {});
  ASSERT_GT(scene.tubelets().size(), 2u);
  RenderSettings s = small(400, 60);
  s.color_by = ColorBy::sigma;
  s.ambient = 1;
  s.diffuse = 0;
  Camera cam;
  cam.position = {20, -120, 0};
  cam.target = {20, 0, 0};
  cam.up = {0, 0, 1};
  cam.fovy_degrees = 3.5;
  Framebuffer fb(s.width, s.height);
  render_frame(scene, cam, s, fb);
  // Along the middle row the colour map's value may only change a little from pixel to pixel.
  const std::vector<float> rgb = fb.rgb();
  const int y = s.height / 2;
  float largest_step = 0;
  int hits = 0;
  for (int x = 1; x < s.width; ++x) {
    const std::size_t a = std::size_t(y) * s.width + x - 1, b = a + 1;
    if (fb.element()[a] == kNoElement || fb.element()[b] == kNoElement) continue;
    ++hits;
    for (int ch = 0; ch < 3; ++ch) largest_step = std::max(largest_step, std::fabs(rgb[3 * b + ch] - rgb[3 * a + ch]));
  }
  EXPECT_GT(hits, s.width / 2);
  RecordProperty("largest_step", std::to_string(largest_step));
  EXPECT_LT(largest_step, 0.05f) << "a jump in colour where one tubelet of the pair meets the next";
}

TEST(Renderer, RejectsBadSettings) {
  const DataSet d = demo_scene("straight");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  RenderSettings s = small();
  Framebuffer fb(s.width, s.height);
  const Camera cam = fit_to_bounds(scene.bounds(), 4.0f / 3);
  s.width = 0;
  EXPECT_NE(check_settings(s), "");
  s = small();
  s.ao_samples = -1;
  EXPECT_THROW(render_frame(scene, cam, s, fb), std::invalid_argument);
  s = small(50, 50);
  EXPECT_THROW(render_frame(scene, cam, s, fb), std::invalid_argument) << "framebuffer size mismatch";
  Camera bad = cam;
  bad.target = bad.position;
  EXPECT_THROW(render_frame(scene, bad, small(), fb), std::invalid_argument);
}

TEST(Renderer, EmptySceneRendersBackground) {
  const RenderScene scene(test_device(), {}, {});
  const RenderSettings s = small(16, 16);
  Framebuffer fb(s.width, s.height);
  const RayCounts c = render_frame(scene, {{0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 45}, s, fb);
  EXPECT_EQ(c.primary, 256u);
  EXPECT_EQ(hit_pixels(fb), 0u);
}

}  // namespace
}  // namespace de
