// Elements far from the world origin: a scene's local frame (render_scene.h) and cameras in
// double (camera.h) keep an element 10⁵ cells away as precise as the same element at the origin.
// Both are measured against a long-double reference: the first hit of each pixel's ray over the
// origin scene's tubelets, evaluated by intersect_tubelet<long double>. The far copy has the same
// shape and, its frame's origin being kept in double, the same local coordinates, so the same
// reference applies to it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/demo/demo_scenes.h"
#include "core/geometry/tubelet.h"
#include "core/geometry/tubelet_intersect.h"
#include "core/render/camera.h"
#include "core/render/pick.h"
#include "core/render/renderer.h"
#include "tests/unit/support/render_test_support.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

using LD = long double;
constexpr float kInf = std::numeric_limits<float>::infinity();

// About 10⁵ cells in each axis, with a fractional part, so that float (spacing 2⁻⁷ = 0.0078 at
// 10⁵, 2⁻⁸ at 4·10⁴) rounds every absolute coordinate.
const Vec3d kFar{100000.3, -73000.7, 41000.1};

Element translated(Element e, const Vec3d& d) {
  for (Sample& s : e.samples) s.c = s.c + d;
  return e;
}

Camera shifted(Camera c, const Vec3d& d) {
  c.position = c.position + d;
  c.target = c.target + d;
  return c;
}

// The first hit over all tubelets of the ray org + t·dir (a scene's local frame), evaluated in
// long double: depth is the distance from org, cosine |n̂·d̂| the incidence (0: grazing).
struct ReferenceHit {
  bool hit = false;
  LD depth = 0, cosine = 0;
  std::uint32_t segment = 0;
};

ReferenceHit first_hit(std::span<const Tubelet> tubelets, const Vec3f& org, const Vec3f& dir) {
  ReferenceHit r;
  float best = kInf;
  TubeletHit first;
  for (const Tubelet& tb : tubelets) {
    TubeletHit h;
    if (!intersect_tubelet<LD>(tb, org, dir, 0.0f, best, h)) continue;
    best = h.t;
    first = h;
    r.hit = true;
    r.segment = tb.segment;
  }
  if (r.hit) {
    const Vec3<LD> d(dir), n(first.normal);
    r.depth = LD(best) * length(d);
    r.cosine = std::fabs(dot(d, n)) / (length(d) * length(n));
  }
  return r;
}

// The reference at every pixel centre of a width × height image, with the rays pick() traces
// (pick.cpp): CameraRays in the frame of `origin`.
std::vector<ReferenceHit> reference_image(std::span<const Tubelet> tubelets, const Camera& camera, int width, int height,
                                          const Vec3d& origin) {
  const CameraRays rays(camera, width, height, origin);
  std::vector<ReferenceHit> out;
  out.reserve(std::size_t(width) * height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) out.push_back(first_hit(tubelets, rays.origin(), rays.plane_direction(x + 0.5f, y + 0.5f)));
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}
double maximum(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// How a set of hits (a scene's picks, or a hand-made set of tubelets) compares with a reference.
// Two measures of a hit's error, both relative to the reference depth: the depth error
// |depth − depth_ref|, and the surface offset |depth − depth_ref|·cos θ (θ the reference's
// incidence), the hit's distance from the reference surface along its normal. Near the
// silhouette a depth is ill conditioned (a surface moved by ε moves a hit by ε/cos θ along the
// ray, up to √(2ρε) at a grazing one, ρ the radius of curvature), the offset is not; so depth
// errors are also taken apart on the steep hits (cos θ ≥ kSteep).
constexpr double kSteep = 0.1;

struct Agreement {
  int hits = 0;
  int hit_miss_differs = 0;  // pixels where one hits and the other misses
  int segment_differs = 0;   // pixels both hit, on different sample pairs
  std::vector<double> relative_depth_error, relative_surface_offset, steep_relative_depth_error;

  void add(const std::optional<double>& depth, std::uint32_t segment, const ReferenceHit& ref) {
    hits += depth.has_value();
    if (depth.has_value() != ref.hit) {
      ++hit_miss_differs;
      return;
    }
    if (!ref.hit) return;
    segment_differs += segment != ref.segment;
    const LD err = std::fabs(LD(*depth) - ref.depth);
    relative_depth_error.push_back(double(err / ref.depth));
    relative_surface_offset.push_back(double(err * ref.cosine / ref.depth));
    if (ref.cosine >= kSteep) steep_relative_depth_error.push_back(double(err / ref.depth));
  }
  double median_error() const { return median(relative_depth_error); }
  double max_error() const { return maximum(relative_depth_error); }
  double max_steep_error() const { return maximum(steep_relative_depth_error); }
  double median_offset() const { return median(relative_surface_offset); }
  double max_offset() const { return maximum(relative_surface_offset); }
};

void record(const std::string& prefix, const Agreement& a) {
  ::testing::Test::RecordProperty(prefix + "_hits", a.hits);
  ::testing::Test::RecordProperty(prefix + "_hit_miss_differs", a.hit_miss_differs);
  ::testing::Test::RecordProperty(prefix + "_segment_differs", a.segment_differs);
  ::testing::Test::RecordProperty(prefix + "_relative_depth_error_median", sci(a.median_error()));
  ::testing::Test::RecordProperty(prefix + "_relative_depth_error_max", sci(a.max_error()));
  ::testing::Test::RecordProperty(prefix + "_relative_depth_error_max_steep", sci(a.max_steep_error()));
  ::testing::Test::RecordProperty(prefix + "_relative_surface_offset_median", sci(a.median_offset()));
  ::testing::Test::RecordProperty(prefix + "_relative_surface_offset_max", sci(a.max_offset()));
  std::cout << "[ stats    ] " << prefix << ": " << a.hits << " hits, " << a.hit_miss_differs << " hit/miss and "
            << a.segment_differs << " segments differ; relative depth error median " << sci(a.median_error()) << " max "
            << sci(a.max_error()) << " (steep hits " << sci(a.max_steep_error()) << "); relative surface offset median "
            << sci(a.median_offset()) << " max " << sci(a.max_offset()) << "\n";
}

// A close-up of one joint: an element, and a camera a few section radii from one of its
// interior samples, where the tubelets of two sample pairs meet.
struct CloseUp {
  Element element;
  Camera camera;
};

// The helix demo scene's element (sections 2.5 × 1 that turn three times, a mitred joint at each
// of its 61 samples): seen from outside the helix, 3 section radii (7.5 cells) from the middle
// sample's centre, the far side of the helix in the background.
CloseUp helix_close_up() {
  const Element e = demo_scene("helix").elements.at(0);
  const std::size_t k = e.samples.size() / 2;
  const Sample& s = e.samples[k];
  const Vec3d outward = normalize(Vec3d{s.c.x, s.c.y, 0});
  return {e, Camera{s.c + 3 * std::max(s.r1, s.r2) * outward, s.c, sample_tangent(e, k), 40}};
}

// A random bent element: 7 samples, bends of 15° to 110° (mitred up to 90°, round beyond, and
// round where a segment is too short for both its mitres), eccentric sections (1.5:1 to 4:1)
// at random angles. The camera looks at the middle joint across its bend plane.
CloseUp random_close_up(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  const int n = 7;
  std::vector<Vec3d> c(n);
  std::vector<double> angle(n), r1(n), r2(n);
  Vec3d dir = normalize(Vec3d{gauss(rng), gauss(rng), gauss(rng)});
  c[0] = {10 * (uni(rng) - 0.5), 10 * (uni(rng) - 0.5), 10 * (uni(rng) - 0.5)};
  for (int k = 0; k < n; ++k) {
    if (k > 0) {
      c[k] = c[k - 1] + (3 + 3 * uni(rng)) * dir;
      // Turn dir by 15°..110° about a random axis ⊥ dir.
      const Vec3d axis = normalize(cross(dir, Vec3d{gauss(rng), gauss(rng), gauss(rng)}));
      const double bend = (15 + 95 * uni(rng)) * std::numbers::pi / 180;
      dir = normalize(std::cos(bend) * dir + std::sin(bend) * cross(axis, dir));
    }
    angle[k] = 2 * std::numbers::pi * uni(rng);
    r1[k] = 0.8 + 1.2 * uni(rng);
    r2[k] = r1[k] / (1.5 + 2.5 * uni(rng));
  }
  const Element e = element_along(1, c, angle, r1, r2);
  const std::size_t k = n / 2;
  const Vec3d t_in = normalize(c[k] - c[k - 1]), t_out = normalize(c[k + 1] - c[k]);
  const Vec3d across = normalize(cross(t_in, t_out));
  const Vec3d up = normalize(t_in + t_out);
  return {e, Camera{c[k] + 3 * r1[k] * across, c[k], up, 40}};
}

// Picks every pixel of a width × height image of the close-up at the origin and of its copy
// moved by d (camera moved with it, in double), and compares both with the reference.
// `silhouettes`: the view must show background too (a random element may fill it).
void expect_far_copy_as_precise(const std::string& label, const CloseUp& cu, const Vec3d& d, bool silhouettes) {
  SCOPED_TRACE(label);
  constexpr int kWidth = 128, kHeight = 96;
  const TubeletSettings settings;
  const Element far_element = translated(cu.element, d);
  const Camera far_camera = shifted(cu.camera, d);
  const RenderScene near(test_device(), {&cu.element}, settings);
  const RenderScene far(test_device(), {&far_element}, settings);
  // The far scene's frame sits at the far element, as the near one at the near element.
  EXPECT_LT(length(far.origin() - d - near.origin()), 1e-9);
  ASSERT_EQ(near.tubelets().size(), far.tubelets().size());

  const std::vector<ReferenceHit> ref = reference_image(near.tubelets(), cu.camera, kWidth, kHeight, near.origin());
  // For the diagnosis only: the far scene's own tubelets in long double, with its own rays.
  const std::vector<ReferenceHit> far_ref = reference_image(far.tubelets(), far_camera, kWidth, kHeight, far.origin());
  Agreement near_figures, far_figures, far_own, far_ref_figures;
  int reference_hits = 0, far_vs_near_hit_miss = 0, far_vs_near_segment = 0;
  double worst_point = 0, worst_point_beyond_depth = 0;  // steep hits; all hits, beyond |Δdepth|
  auto depth_of = [](const ReferenceHit& h) { return h.hit ? std::optional<double>(double(h.depth)) : std::nullopt; };
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      const std::size_t i = std::size_t(y) * kWidth + x;
      const ReferenceHit& r = ref[i];
      reference_hits += r.hit;
      const auto pn = pick(near, cu.camera, kWidth, kHeight, x + 0.5, y + 0.5);
      const auto pf = pick(far, far_camera, kWidth, kHeight, x + 0.5, y + 0.5);
      auto depth = [](const std::optional<PickResult>& p) { return p ? std::optional<double>(p->depth) : std::nullopt; };
      near_figures.add(depth(pn), pn ? pn->segment : 0, r);
      far_figures.add(depth(pf), pf ? pf->segment : 0, r);
      far_own.add(depth(pf), pf ? pf->segment : 0, far_ref[i]);
      far_ref_figures.add(depth_of(far_ref[i]), far_ref[i].segment, r);
      far_vs_near_hit_miss += pn.has_value() != pf.has_value();
      if (pn && pf) {
        far_vs_near_segment += pn->segment != pf->segment;
        const double moved = length((pf->point - d) - pn->point);
        if (r.hit && r.cosine >= kSteep) worst_point = std::max(worst_point, moved);
        worst_point_beyond_depth = std::max(worst_point_beyond_depth, moved - std::fabs(double(pf->depth) - pn->depth));
      }
    }
  const int pixels = kWidth * kHeight;
  const int grazing = std::max(2, pixels / 500);  // 0.2%: rays that graze the surface
  ::testing::Test::RecordProperty(label + "_reference_hits", reference_hits);
  record(label + "_origin", near_figures);
  record(label + "_far", far_figures);
  record(label + "_far_vs_its_own_reference", far_own);
  record(label + "_far_reference_vs_origin_reference", far_ref_figures);
  ::testing::Test::RecordProperty(label + "_far_vs_origin_hit_miss_differs", far_vs_near_hit_miss);
  ::testing::Test::RecordProperty(label + "_far_vs_origin_segment_differs", far_vs_near_segment);
  ::testing::Test::RecordProperty(label + "_max_world_point_difference_steep", sci(worst_point));
  ::testing::Test::RecordProperty(label + "_max_world_point_difference_beyond_depth", sci(worst_point_beyond_depth));
  std::cout << "[ stats    ] " << label << ": " << pixels << " pixels, reference hits " << reference_hits
            << "; far vs origin: " << far_vs_near_hit_miss << " hit/miss and " << far_vs_near_segment
            << " segments differ, world points within " << sci(worst_point) << " (steep hits), " << sci(worst_point_beyond_depth)
            << " beyond the depth difference (all)\n";

  // The view is a close-up: the tube shows (and background, where asked).
  EXPECT_GT(reference_hits, pixels / 10);
  if (silhouettes) {
    EXPECT_LT(reference_hits, pixels * 9 / 10);
  }
  EXPECT_LE(std::abs(far_figures.hits - near_figures.hits), grazing);
  EXPECT_LE(far_vs_near_hit_miss, grazing);
  EXPECT_LE(near_figures.hit_miss_differs, grazing);
  EXPECT_LE(far_figures.hit_miss_differs, grazing);
  // Segments differ only on rays that meet a joint's plane within rounding of it.
  EXPECT_LE(near_figures.segment_differs, grazing);
  EXPECT_LE(far_figures.segment_differs, grazing);
  EXPECT_LE(far_vs_near_segment, grazing);
  // The frame's origin is kept in double, so the far scene's local coordinates are the origin
  // scene's floats (measured: the same depth errors to the last digit, median 3.3e-8, max 1.5e-7
  // on the helix). A float origin 10⁵ cells out rounded them differently: up to 73× the origin's
  // largest depth error at grazing pixels. So the far scene must match the origin scene.
  // The largest errors may differ by one float step: a far element's samples c + d hold c to
  // 2⁻³⁵ only (doubles near 10⁵), which can flip the float rounding of a local coordinate
  // (DE_TEST_SEED=945184605: largest relative depth error 1.59e-7 far against 1.34e-7 near).
  const double one_float_step = std::numeric_limits<float>::epsilon();
  EXPECT_LT(near_figures.max_error(), 1e-5);
  EXPECT_LE(far_figures.max_error(), near_figures.max_error() + one_float_step);
  EXPECT_LE(far_figures.median_error(), 1.01 * near_figures.median_error() + 1e-12);
  EXPECT_LE(far_figures.max_offset(), near_figures.max_offset() + one_float_step);
  EXPECT_LE(far_own.max_error(), near_figures.max_error() + one_float_step);
  // World points come back in double: the far hit minus d is the near one, and where the two
  // depths differ (at grazing hits) the points differ by no more than that.
  EXPECT_LT(worst_point, 1e-4);
  EXPECT_LT(worst_point_beyond_depth, 1e-5);
}

// With absolute float tubelets (how scenes were built before the local frame) this would fail:
// the far copy's c0 are rounded to float's spacing at 10⁵ (2⁻⁷ = 0.0078 in x and y, 2⁻⁸ in z), so
// each tubelet moves by up to 4·10⁻³ cells, independently of its neighbours. In the helix
// close-up (AbsoluteFloatTubeletsAreFarLessPreciseThanTheLocalFrame, below) that is a relative
// depth error of median 2·10⁻⁴ (~10⁻³ cells; the local frame's float kernels: 3·10⁻⁸) and max
// 2.2 (a ray through a crack the rounding opens at a joint, onto the far side of the helix), a
// relative surface offset up to 0.1 (float kernels: 2·10⁻⁷), and hit/miss and segment changes: it
// fails every depth check here, and the world points' 10⁻⁴ cells, by orders of magnitude.
TEST(FarOrigin, HelixJointPicksAsPreciselyAsAtTheOrigin) { expect_far_copy_as_precise("helix", helix_close_up(), kFar, true); }

TEST(FarOrigin, RandomBentElementPicksAsPreciselyAsAtTheOrigin) {
  const std::uint64_t seed = test_seed();
  std::mt19937_64 rng(seed ^ 0xFA40u);
  std::uniform_real_distribution<double> frac(0, 1);
  // 10⁵ cells in each axis, random fractional parts.
  const Vec3d d{100000 + frac(rng), -73000 - frac(rng), 41000 + frac(rng)};
  for (std::uint64_t i = 0; i < 3; ++i)
    expect_far_copy_as_precise("random" + std::to_string(i), random_close_up(seed * 3 + i), d, false);
}

// The renderer's first frame (packets of 8, as by default) of both scenes: the same depth, element
// and segment at every pixel but a few where a ray grazes the surface or a joint's plane.
TEST(FarOrigin, FirstFrameBuffersMatchTheOriginScene) {
  for (const bool packets : {true, false}) {
    SCOPED_TRACE(packets ? "packets" : "single rays");
    const CloseUp cu = helix_close_up();
    const Element far_element = translated(cu.element, kFar);
    const RenderScene near(test_device(), {&cu.element}, TubeletSettings{});
    const RenderScene far(test_device(), {&far_element}, TubeletSettings{});
    RenderSettings s;
    s.width = 96;
    s.height = 72;
    s.packets = packets;
    Framebuffer fb_near(s.width, s.height), fb_far(s.width, s.height);
    render_frame(near, cu.camera, s, fb_near);
    render_frame(far, shifted(cu.camera, kFar), s, fb_far);
    int hits = 0, element_differs = 0, segment_differs = 0;
    double worst = 0;
    for (std::size_t p = 0; p < fb_near.depth().size(); ++p) {
      const bool hn = fb_near.element()[p] != kNoElement, hf = fb_far.element()[p] != kNoElement;
      hits += hn;
      element_differs += fb_near.element()[p] != fb_far.element()[p];
      if (!(hn && hf)) continue;
      segment_differs += fb_near.segment()[p] != fb_far.segment()[p];
      worst = std::max(worst, double(std::fabs(fb_far.depth()[p] - fb_near.depth()[p]) / fb_near.depth()[p]));
    }
    const std::string prefix = packets ? "packets" : "single";
    RecordProperty(prefix + "_hits", hits);
    RecordProperty(prefix + "_element_differs", element_differs);
    RecordProperty(prefix + "_segment_differs", segment_differs);
    RecordProperty(prefix + "_max_relative_depth_difference", sci(worst));
    std::cout << "[ stats    ] first frame, " << prefix << ": " << hits << " hits, " << element_differs << " element and "
              << segment_differs << " segment ids differ, relative depth difference max " << sci(worst) << "\n";
    EXPECT_GT(hits, s.width * s.height / 10);
    EXPECT_LE(element_differs, 3);
    EXPECT_LE(segment_differs, 3);
    EXPECT_LT(worst, 1e-5);
  }
}

// Why the local frame exists: the far helix's tubelets built in absolute float coordinates
// (append_tubelets with the default origin), evaluated by the same long-double kernel, are off
// the reference by far more than the local-frame ones. Two ways: the absolute tubelets carried
// exactly into the origin scene's frame (the storage error alone, with the origin scene's rays),
// and traced as the old renderer did, from the camera rounded to float at 10⁵.
TEST(FarOrigin, AbsoluteFloatTubeletsAreFarLessPreciseThanTheLocalFrame) {
  constexpr int kWidth = 64, kHeight = 48;
  const CloseUp cu = helix_close_up();
  const Element far_element = translated(cu.element, kFar);
  const Camera far_camera = shifted(cu.camera, kFar);
  const RenderScene near(test_device(), {&cu.element}, TubeletSettings{});
  const RenderScene far(test_device(), {&far_element}, TubeletSettings{});
  std::vector<Tubelet> absolute;
  append_tubelets(far_element, 0, TubeletSettings{}, absolute);
  ASSERT_EQ(absolute.size(), near.tubelets().size());
  std::vector<Tubelet> carried = absolute;  // into the near frame: exact differences in double
  for (Tubelet& tb : carried) tb.c0 = Vec3f((Vec3d(tb.c0) - kFar) - near.origin());

  const std::vector<ReferenceHit> ref = reference_image(near.tubelets(), cu.camera, kWidth, kHeight, near.origin());
  const std::vector<ReferenceHit> local = reference_image(far.tubelets(), far_camera, kWidth, kHeight, far.origin());
  const std::vector<ReferenceHit> stored = reference_image(carried, cu.camera, kWidth, kHeight, near.origin());
  const std::vector<ReferenceHit> old = reference_image(absolute, far_camera, kWidth, kHeight, {0, 0, 0});
  Agreement a_local, a_stored, a_old;
  auto depth = [](const ReferenceHit& h) { return h.hit ? std::optional<double>(double(h.depth)) : std::nullopt; };
  for (std::size_t p = 0; p < ref.size(); ++p) {
    a_local.add(depth(local[p]), local[p].segment, ref[p]);
    a_stored.add(depth(stored[p]), stored[p].segment, ref[p]);
    a_old.add(depth(old[p]), old[p].segment, ref[p]);
  }
  record("local_frame", a_local);
  record("absolute_float_storage", a_stored);
  record("absolute_float_old_renderer", a_old);
  // The local frame passes what expect_far_copy_as_precise asks; the absolute float tubelets
  // fail each of its depth checks, the typical pixel by orders of magnitude.
  EXPECT_LT(a_local.max_error(), 1e-5);
  EXPECT_LT(a_local.max_offset(), 1e-6);
  for (const Agreement* a : {&a_stored, &a_old}) {
    EXPECT_GT(a->max_error(), 1e-5);
    EXPECT_GT(a->median_error(), 100 * std::max(a_local.median_error(), 3e-8));
    EXPECT_GT(a->max_offset(), 100 * std::max(a_local.max_offset(), 1e-7));
  }
}

}  // namespace
}  // namespace de
