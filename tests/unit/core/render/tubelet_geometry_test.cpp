// The Embree user geometry: packets of 4, 8 and 16 agree with single rays and leave masked
// lanes alone; occlusion likewise; filter functions see every candidate and can reject it;
// Embree's traversal (its boxes and its ray bounds, whichever ISA it runs) loses none of the
// kernel's hits on the stability families.
#include "core/render/tubelet_geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "core/demo/demo_scenes.h"
#include "core/geometry/tubelet_intersect.h"
#include "core/render/render_scene.h"
#include "tests/stability/ray_families.h"
#include "tests/unit/support/render_test_support.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Probe {
  Vec3f org, dir;
};

// A ray given in world coordinates, moved into the scene's local frame.
Probe local(const RenderScene& scene, const Vec3d& world_org, const Vec3f& dir) {
  return {Vec3f(world_org - scene.origin()), dir};
}

std::vector<Probe> random_probes(const Box3f& box, std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::normal_distribution<float> g(0, 1);
  std::vector<Probe> out;
  const Vec3f ext = box.hi - box.lo;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f target{box.lo.x + u(rng) * ext.x, box.lo.y + u(rng) * ext.y, box.lo.z + u(rng) * ext.z};
    const Vec3f d = normalize(Vec3f{g(rng), g(rng), g(rng)});
    out.push_back({target - 2 * length(ext) * d, d});
  }
  return out;
}

RTCRayHit single(const RenderScene& scene, const Probe& p) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray = {p.org.x, p.org.y, p.org.z, 0, p.dir.x, p.dir.y, p.dir.z, 0, kInf, 0xFFFFFFFFu, 0, 0};
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene.handle(), &ctx, &rh);
  return rh;
}

template <int N, class RayHitN, class Fn>
void check_packets(const RenderScene& scene, const std::vector<Probe>& probes, Fn intersect_n, std::mt19937_64& rng) {
  for (std::size_t base = 0; base + N <= probes.size(); base += N) {
    alignas(64) int valid[N];
    alignas(64) RayHitN rh;
    for (int i = 0; i < N; ++i) {
      const Probe& p = probes[base + i];
      valid[i] = (rng() % 4 == 0) ? 0 : -1;  // a quarter of the lanes masked off
      rh.ray.org_x[i] = p.org.x;
      rh.ray.org_y[i] = p.org.y;
      rh.ray.org_z[i] = p.org.z;
      rh.ray.dir_x[i] = p.dir.x;
      rh.ray.dir_y[i] = p.dir.y;
      rh.ray.dir_z[i] = p.dir.z;
      rh.ray.tnear[i] = 0;
      rh.ray.tfar[i] = kInf;
      rh.ray.time[i] = 0;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = 0;
      rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[i] = 12345;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    intersect_n(valid, scene.handle(), &ctx, &rh);
    for (int i = 0; i < N; ++i) {
      if (valid[i] == 0) {
        EXPECT_EQ(rh.ray.tfar[i], kInf) << "a masked lane was changed";
        EXPECT_EQ(rh.hit.geomID[i], RTC_INVALID_GEOMETRY_ID);
        EXPECT_EQ(rh.hit.primID[i], 12345u);
        continue;
      }
      const RTCRayHit one = single(scene, probes[base + i]);
      ASSERT_EQ(rh.hit.geomID[i], one.hit.geomID);
      if (one.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      EXPECT_EQ(rh.hit.primID[i], one.hit.primID);
      EXPECT_EQ(rh.ray.tfar[i], one.ray.tfar);
      EXPECT_EQ(rh.hit.Ng_x[i], one.hit.Ng_x);
    }
  }
}

TEST(TubeletGeometry, PacketsAgreeWithSingleRaysAndHonourTheValidMask) {
  const DataSet d = demo_scene("population");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  const auto probes = random_probes(scene.local_bounds(), 4096, test_seed());
  std::mt19937_64 rng(test_seed());
  // Embree keeps a packet (and its valid mask) intact only for the widths the CPU runs natively;
  // otherwise it re-packs the rays and may trace masked-off lanes (rtcIntersect4/8/16 docs: "may
  // change the ray packet size"). The renderer reads back only its valid lanes, so it is right
  // either way; the mask contract is checked where Embree makes it.
  const auto native = [](RTCDeviceProperty p) { return rtcGetDeviceProperty(test_device().get(), p) != 0; };
  if (native(RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED)) check_packets<4, RTCRayHit4>(scene, probes, rtcIntersect4, rng);
  if (native(RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)) check_packets<8, RTCRayHit8>(scene, probes, rtcIntersect8, rng);
  if (native(RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) check_packets<16, RTCRayHit16>(scene, probes, rtcIntersect16, rng);
  std::size_t hits = 0;
  for (const Probe& p : probes) hits += single(scene, p).hit.geomID != RTC_INVALID_GEOMETRY_ID;
  EXPECT_GT(hits, probes.size() / 20);
}

// The stiff cases of the stability harness (far from the origin, grazing, parallel, radii to
// 10⁻⁴, rays starting on the surface, ...) traced through Embree, one tubelet a scene: Embree's
// box tests and its ray interval may not drop or move a hit the kernel finds on its own, and
// occlusion agrees. Under each ISA Embree runs here (deploy/test.sh forces each).
TEST(TubeletGeometry, EmbreeLosesNoHitOfTheKernelInAnyStabilityFamily) {
  for (const stability::Family f : stability::all_families()) {
    std::size_t hits = 0, differ = 0;
    for (const stability::RayCase& c : stability::make_family(f, 1500, test_seed())) {
      TubeletHit direct;
      const bool kernel = intersect_tubelet(c.tubelet, c.org, c.dir, c.tnear, c.tfar, direct);
      const TubeletGeometry geometry(test_device(), std::vector<Tubelet>{c.tubelet});
      RTCScene scene = rtcNewScene(test_device().get());
      rtcAttachGeometry(scene, geometry.handle());
      rtcCommitScene(scene);
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      RTCRayHit rh{};
      rh.ray = {c.org.x, c.org.y, c.org.z, c.tnear, c.dir.x, c.dir.y, c.dir.z, 0, c.tfar, 0xFFFFFFFFu, 0, 0};
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      RTCRay occ = rh.ray;
      occ.tfar = c.tfar;
      rtcOccluded1(scene, &ctx, &occ);
      rtcReleaseScene(scene);
      const bool embree = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      hits += kernel;
      differ += embree != kernel || (kernel && rh.ray.tfar != direct.t) || (occ.tfar < 0) != kernel;
    }
    EXPECT_EQ(differ, 0u) << stability::family_name(f);
    EXPECT_GT(hits, 50u) << stability::family_name(f) << " hardly hits: it tests nothing";
  }
}

TEST(TubeletGeometry, OccludedPacketsAgreeWithSingleRays) {
  const DataSet d = demo_scene("population");
  const RenderScene scene(test_device(), pointers(d.elements), {});
  const auto probes = random_probes(scene.local_bounds(), 2048, test_seed() + 1);
  // Masked-off lanes stay untouched only where 8 is a native width (see above).
  const bool native8 = rtcGetDeviceProperty(test_device().get(), RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) != 0;
  for (std::size_t base = 0; base + 8 <= probes.size(); base += 8) {
    alignas(32) int valid[8];
    alignas(32) RTCRay8 r;
    for (int i = 0; i < 8; ++i) {
      const Probe& p = probes[base + i];
      valid[i] = i % 3 == 0 ? 0 : -1;
      r.org_x[i] = p.org.x;
      r.org_y[i] = p.org.y;
      r.org_z[i] = p.org.z;
      r.dir_x[i] = p.dir.x;
      r.dir_y[i] = p.dir.y;
      r.dir_z[i] = p.dir.z;
      r.tnear[i] = 0;
      r.tfar[i] = kInf;
      r.time[i] = 0;
      r.mask[i] = 0xFFFFFFFFu;
      r.id[i] = 0;
      r.flags[i] = 0;
    }
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded8(valid, scene.handle(), &ctx, &r);
    for (int i = 0; i < 8; ++i) {
      if (valid[i] == 0) {
        if (native8) {
          EXPECT_EQ(r.tfar[i], kInf);
        }
        continue;
      }
      const bool hit = single(scene, probes[base + i]).hit.geomID != RTC_INVALID_GEOMETRY_ID;
      EXPECT_EQ(r.tfar[i] < 0, hit);
    }
  }
}

// A context filter that rejects every hit on one scene element (or on one of its sample pairs),
// and counts what it saw.
struct RejectElement {
  RTCIntersectContext base;  // first member: Embree passes &base back to the filter
  const RenderScene* scene;
  std::uint32_t rejected_element;
  std::optional<std::uint32_t> rejected_segment;  // none: every segment
  int calls = 0;
};

void reject_filter(const RTCFilterFunctionNArguments* args) {
  auto* self = reinterpret_cast<RejectElement*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    ++self->calls;
    const HitSource s = self->scene->source(RTCHitN_primID(args->hit, args->N, i));
    if (s.element == self->rejected_element && (!self->rejected_segment || s.segment == *self->rejected_segment))
      args->valid[i] = 0;
  }
}

TEST(TubeletGeometry, FilterFunctionsSeeCandidatesAndCanRejectThem) {
  // Two parallel tubes along x, one behind the other as seen from −y.
  std::vector<Element> tubes = {straight_tube(1, 20, 1, 1, 5), straight_tube(2, 20, 1, 1, 5)};
  for (Sample& s : tubes[1].samples) s.c.y += 10;
  const RenderScene scene(test_device(), pointers(tubes), {}, GeometryKind::tubelets, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  const Probe ray = local(scene, {12.5, -20, 0}, {0, 1, 0});  // mid-segment
  const RTCRayHit plain = single(scene, ray);
  ASSERT_NE(plain.hit.geomID, RTC_INVALID_GEOMETRY_ID);
  ASSERT_EQ(scene.source(plain.hit.primID).element, 0u);

  RejectElement ctx{};
  rtcInitIntersectContext(&ctx.base);
  ctx.base.filter = reject_filter;
  ctx.scene = &scene;
  ctx.rejected_element = 0;
  RTCRayHit rh{};
  rh.ray = {ray.org.x, ray.org.y, ray.org.z, 0, ray.dir.x, ray.dir.y, ray.dir.z, 0, kInf, 0xFFFFFFFFu, 0, 0};
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene.handle(), &ctx.base, &rh);
  ASSERT_NE(rh.hit.geomID, RTC_INVALID_GEOMETRY_ID);
  EXPECT_EQ(scene.source(rh.hit.primID).element, 1u) << "the filter rejected the front tube";
  EXPECT_NEAR(rh.ray.tfar, 29.0f, 1e-4f);
  EXPECT_GE(ctx.calls, 2);

  // Occlusion: with the front tube rejected the back one still occludes; with the front tube
  // alone, nothing does.
  RTCRay r = rh.ray;
  r.tfar = kInf;
  ctx.rejected_element = 0;
  rtcOccluded1(scene.handle(), &ctx.base, &r);
  EXPECT_LT(r.tfar, 0);
  std::vector<Element> one = {tubes[0]};
  const RenderScene single_tube(test_device(), pointers(one), {}, GeometryKind::tubelets, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  ctx.scene = &single_tube;
  r.tfar = kInf;
  rtcOccluded1(single_tube.handle(), &ctx.base, &r);
  EXPECT_EQ(r.tfar, kInf);
}

// Leaves of several tubelets answer every query as leaves of one do: the same hit (tubelet,
// distance, normal, attributes), the same occlusion and the same solid at a point, for single
// rays and packets, with the tubelets of the population demo in every joint mode.
TEST(TubeletGeometry, LeavesOfSeveralTubeletsGiveTheSameAnswers) {
  const DataSet d = demo_scene("population");
  for (const JointMode m : {JointMode::gap, JointMode::miter, JointMode::round}) {
    TubeletSettings ts;
    ts.joints = m;
    SceneBuild single_tubelets;
    single_tubelets.leaf_tubelets = 1;
    const RenderScene one(test_device(), pointers(d.elements), ts, GeometryKind::tubelets, RTC_SCENE_FLAG_NONE, single_tubelets);
    ASSERT_EQ(one.leaf_count(), one.primitive_count());
    const auto probes = random_probes(one.local_bounds(), 3000, test_seed() + 7);
    for (const unsigned leaf : {2u, 5u, kMaxLeafTubelets}) {
      SceneBuild build;
      build.leaf_tubelets = leaf;
      build.chain_area_ratio = kInf;  // every run of `leaf` tubelets, whatever their boxes
      const RenderScene chained(test_device(), pointers(d.elements), ts, GeometryKind::tubelets, RTC_SCENE_FLAG_NONE, build);
      ASSERT_EQ(chained.primitive_count(), one.primitive_count());
      EXPECT_LT(chained.leaf_count() * 3 / 2, one.leaf_count()) << "leaves of " << leaf << " hardly chain";
      const std::string what = std::string(joint_mode_name(m)) + ", leaves of " + std::to_string(leaf);
      std::size_t hits = 0, differ = 0, occlusion_differs = 0, solid_differs = 0, inside = 0;
      for (const Probe& p : probes) {
        const RTCRayHit a = single(one, p), b = single(chained, p);
        const bool hit = a.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        hits += hit;
        differ += a.hit.geomID != b.hit.geomID ||
                  (hit && (a.hit.primID != b.hit.primID || a.ray.tfar != b.ray.tfar || a.hit.Ng_x != b.hit.Ng_x ||
                           a.hit.Ng_y != b.hit.Ng_y || a.hit.Ng_z != b.hit.Ng_z || a.hit.u != b.hit.u || a.hit.v != b.hit.v));
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRay ra = a.ray, rb = a.ray;
        ra.tfar = rb.tfar = kInf;
        rtcOccluded1(one.handle(), &ctx, &ra);
        rtcOccluded1(chained.handle(), &ctx, &rb);
        occlusion_differs += (ra.tfar < 0) != (rb.tfar < 0);
        if (!hit) continue;
        // A point just inside the surface hit, and one just outside.
        for (const float into : {1e-3f, -1e-3f}) {
          const Vec3f q = p.org + (a.ray.tfar + into * length(one.local_bounds().hi - one.local_bounds().lo)) * p.dir;
          const auto sa = one.solid_at(Vec3d(q)), sb = chained.solid_at(Vec3d(q));
          inside += sa.has_value();
          solid_differs += sa.has_value() != sb.has_value() || (sa && (sa->prim != sb->prim || sa->u != sb->u));
        }
      }
      EXPECT_EQ(differ, 0u) << what;
      EXPECT_EQ(occlusion_differs, 0u) << what;
      EXPECT_EQ(solid_differs, 0u) << what;
      EXPECT_GT(hits, probes.size() / 20) << what;
      EXPECT_GT(inside, hits / 4) << what;
      // Packets agree with single rays here too (where 8 is a native width: see above).
      if (rtcGetDeviceProperty(test_device().get(), RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED) != 0) {
        std::mt19937_64 rng(test_seed());
        check_packets<8, RTCRayHit8>(chained, probes, rtcIntersect8, rng);
      }
    }
  }
}

TEST(TubeletGeometry, FiltersSeeEveryCandidateOfALeaf) {
  // A U-shaped tube, all its tubelets in one leaf: a ray along +y crosses the near arm
  // (segment 0) and then the far one (segment 4). Rejecting the near arm's hit leaves the far
  // arm's, for intersection and occlusion alike.
  Element u;
  u.id = 3;
  const Vec3d centres[] = {{0, 0, 0}, {10, 0, 0}, {20, 0, 0}, {20, 10, 0}, {10, 10, 0}, {0, 10, 0}};
  for (int k = 0; k < 6; ++k) {
    Sample s;
    s.c = centres[k];
    const Vec3d tangent = normalize(centres[std::min(k + 1, 5)] - centres[std::max(k - 1, 0)]);
    s.q1 = {0, 0, 1};  // ⊥ the plane of the U, so ⊥ every tangent
    s.q2 = cross(s.q1, tangent);
    s.r1 = s.r2 = 1;
    s.sigma = k / 5.0;
    u.samples.push_back(s);
  }
  std::vector<Element> elements = {u};
  SceneBuild build;
  build.leaf_tubelets = kMaxLeafTubelets;
  build.chain_area_ratio = kInf;
  TubeletSettings ts;
  ts.subdivide = false;
  const RenderScene scene(test_device(), pointers(elements), ts, GeometryKind::tubelets, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION,
                          build);
  ASSERT_EQ(scene.leaf_count(), 1u);
  const Probe ray = local(scene, {5, -20, 0}, {0, 1, 0});
  const RTCRayHit plain = single(scene, ray);
  ASSERT_NE(plain.hit.geomID, RTC_INVALID_GEOMETRY_ID);
  ASSERT_EQ(scene.source(plain.hit.primID).segment, 0u);
  EXPECT_NEAR(plain.ray.tfar, 19.0f, 1e-4f);

  RejectElement ctx{};
  rtcInitIntersectContext(&ctx.base);
  ctx.base.filter = reject_filter;
  ctx.scene = &scene;
  ctx.rejected_element = 0;
  ctx.rejected_segment = 0;
  RTCRayHit rh{};
  rh.ray = {ray.org.x, ray.org.y, ray.org.z, 0, ray.dir.x, ray.dir.y, ray.dir.z, 0, kInf, 0xFFFFFFFFu, 0, 0};
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene.handle(), &ctx.base, &rh);
  ASSERT_NE(rh.hit.geomID, RTC_INVALID_GEOMETRY_ID);
  EXPECT_EQ(scene.source(rh.hit.primID).segment, 4u) << "the filter rejected the near arm";
  EXPECT_NEAR(rh.ray.tfar, 29.0f, 1e-4f);
  EXPECT_GE(ctx.calls, 2);

  RTCRay r = rh.ray;
  r.tfar = kInf;
  rtcOccluded1(scene.handle(), &ctx.base, &r);
  EXPECT_LT(r.tfar, 0) << "the far arm still occludes";
  r.tfar = 25;  // the far arm beyond reach
  rtcOccluded1(scene.handle(), &ctx.base, &r);
  EXPECT_EQ(r.tfar, 25.0f) << "only the rejected near arm lies within reach";
}

TEST(TubeletGeometry, ALeafSizeOutOfRangeIsRefused) {
  const Element e = straight_tube(1, 10, 1, 1, 3);
  std::vector<Tubelet> tube;
  append_tubelets(e, 0, {}, tube);
  EXPECT_THROW(TubeletGeometry(test_device(), tube, 0), std::invalid_argument);
  EXPECT_THROW(TubeletGeometry(test_device(), tube, kMaxLeafTubelets + 1), std::invalid_argument);
}

// A tubelet joins its neighbour's leaf only where the union box is smaller (by surface area)
// than the two apart by kChainAreaRatio: the pieces of a thick tube along an axis chain (four
// to a leaf, when the leaf's box is three times a piece's); those of a thin tube along the
// diagonal, whose union boxes would hold mostly empty space, do not; and no leaf spans two
// elements. Without the rule, every run of eight chains.
TEST(TubeletGeometry, LeavesChainOnlyWhereTheirBoxesOverlap) {
  TubeletSettings ts;
  ts.subdivide = false;
  std::vector<Tubelet> along_axis, diagonal, two;
  append_tubelets(straight_tube(1, 16, 2, 2, 17), 0, ts, along_axis);
  std::vector<Vec3d> centres;
  for (int k = 0; k < 17; ++k) centres.push_back(Vec3d{1, 1, 1} * (2.0 * k));
  append_tubelets(
      element_along(2, centres, std::vector<double>(17, 0.0), std::vector<double>(17, 0.2), std::vector<double>(17, 0.2)), 0, ts,
      diagonal);
  append_tubelets(straight_tube(3, 4, 2, 2, 5), 0, ts, two);
  append_tubelets(straight_tube(4, 4, 2, 2, 5), 1, ts, two);
  ASSERT_EQ(along_axis.size(), 16u);
  ASSERT_EQ(diagonal.size(), 16u);
  ASSERT_EQ(two.size(), 8u);
  const TubeletGeometry thick(test_device(), along_axis), thin(test_device(), diagonal), pair(test_device(), two);
  EXPECT_EQ(thick.leaves().size(), 4u);
  EXPECT_EQ(thin.leaves().size(), 16u);
  ASSERT_EQ(pair.leaves().size(), 2u);
  EXPECT_EQ(pair.leaves()[1].first, 4u);
  const TubeletGeometry every_run(test_device(), diagonal, kMaxLeafTubelets, kInf);
  EXPECT_EQ(every_run.leaves().size(), 2u);
  EXPECT_THROW(TubeletGeometry(test_device(), diagonal, kMaxLeafTubelets, std::nanf("")), std::invalid_argument);
}

// The leaves' boxes are computed once with the leaves and held for Embree's bounds callback:
// the same, bit for bit, as the union of their tubelets' boxes computed anew once they are let
// go, at every leaf size; and a scene built from them holds every tubelet's box.
TEST(TubeletGeometry, LeafBoxesHeldForEmbreeAreTheUnionOfTheirTubelets) {
  const DataSet population = demo_scene("population", 1);
  std::vector<Tubelet> tubelets;
  for (std::uint32_t i = 0; i < population.elements.size(); ++i)
    append_tubelets(population.elements[i], i, TubeletSettings{}, tubelets);
  for (const unsigned leaf_size : {1u, 3u, kMaxLeafTubelets}) {
    TubeletGeometry geometry(test_device(), tubelets, leaf_size);
    if (leaf_size == 1) ASSERT_EQ(geometry.leaves().size(), tubelets.size());
    else ASSERT_LT(geometry.leaves().size(), tubelets.size());
    std::vector<Box3f> held;
    for (unsigned l = 0; l < geometry.leaves().size(); ++l) held.push_back(geometry.leaf_bounds(l));
    RTCScene scene = rtcNewScene(test_device().get());
    rtcAttachGeometry(scene, geometry.handle());
    rtcCommitScene(scene);
    RTCBounds b;
    rtcGetSceneBounds(scene, &b);
    rtcReleaseScene(scene);
    const std::size_t bytes = geometry.bytes();
    geometry.scene_built();
    EXPECT_EQ(bytes - geometry.bytes(), geometry.leaves().size() * sizeof(Box3f));
    for (unsigned l = 0; l < geometry.leaves().size(); ++l) {
      const Box3f again = geometry.leaf_bounds(l);
      ASSERT_EQ(std::memcmp(&again, &held[l], sizeof(Box3f)), 0) << "leaf " << l << " of leaves of " << leaf_size;
    }
    for (const Tubelet& tb : tubelets) {
      const Box3f box = tubelet_bounds(tb);
      ASSERT_TRUE(box.lo.x >= b.lower_x && box.lo.y >= b.lower_y && box.lo.z >= b.lower_z && box.hi.x <= b.upper_x &&
                  box.hi.y <= b.upper_y && box.hi.z <= b.upper_z);
    }
  }
}

TEST(TubeletGeometry, HitAttributesLocateTheHit) {
  std::vector<Element> tube = {straight_tube(7, 40, 2, 2, 9)};
  const RenderScene scene(test_device(), pointers(tube), TubeletSettings{});
  const RTCRayHit h = single(scene, local(scene, {12.5, -10, 0}, {0, 1, 0}));
  ASSERT_NE(h.hit.geomID, RTC_INVALID_GEOMETRY_ID);
  const HitSource src = scene.source(h.hit.primID);
  EXPECT_EQ(scene.elements()[src.element].id, 7u);
  EXPECT_EQ(src.segment, 2u);  // samples every 5 cells: x = 12.5 is in segment 2
  EXPECT_NEAR(h.hit.u, 0.5f, 1e-5f);
  EXPECT_EQ(h.hit.v, 0.0f);
  EXPECT_NEAR(h.ray.tfar, 8.0f, 1e-5f);
}

}  // namespace
}  // namespace de
