// The chain reject against the exact double kernel and against the scalar reject it vectorises:
// no lane the exact kernel hits is dropped, on every stability family and on the consecutive
// tubelets of bent elements, and it rejects what the scalar reject rejects.
#include "core/geometry/chain_reject.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "core/demo/demo_scenes.h"
#include "core/geometry/tubelet_intersect.h"
#include "tests/stability/ray_families.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Tally {
  std::size_t tests = 0, hits = 0, misses = 0, rejected = 0, differ_from_scalar = 0;
};

// Every ray against every lane of the chain, in vectors of 8 lanes (or what the build has) and
// of 4 and 1 (the steps an SSE or a scalar build takes). A chain short enough for a block of 4
// lanes gives the same bits there as in a block of 8.
void check_chain(const std::vector<Tubelet>& tubes, const std::vector<stability::RayCase>& rays, Tally& tally) {
  ChainReject<kChainLanes> chain;
  ChainReject<kShortChainLanes> short_chain;
  const unsigned n = unsigned(tubes.size());
  const bool is_short = n <= kShortChainLanes;
  bool any_joint = false;
  for (unsigned k = 0; k < n; ++k) {
    chain.set(k, tubes[k]);
    if (is_short) short_chain.set(k, tubes[k]);
    any_joint = any_joint || tubes[k].joint.present();
  }
  for (const auto& r : rays) {
    std::uint32_t kept[3];
    float entry[3][kChainLanes];
    const unsigned widths[3] = {kChainLanes, 4, 1};
    for (int w = 0; w < 3; ++w) {
      kept[w] = w == 0 ? chain_maybe_hit(chain, n, any_joint, r.org, r.dir, r.tnear, r.tfar, entry[w])
                       : chain_maybe_hit_at_width(widths[w], chain, n, any_joint, r.org, r.dir, r.tnear, r.tfar, entry[w]);
      ASSERT_EQ(kept[w] >> n, 0u) << "a lane past the chain kept, width " << widths[w];
    }
    // A block of 4 lanes: the same bits as a block of 8 in vectors of the same width.
    for (const int w : {1, 2}) {
      if (!is_short) break;
      float entry4[kChainLanes];
      const std::uint32_t kept4 =
          w == 1 ? chain_maybe_hit(short_chain, n, any_joint, r.org, r.dir, r.tnear, r.tfar, entry4)
                 : chain_maybe_hit_at_width(widths[w], short_chain, n, any_joint, r.org, r.dir, r.tnear, r.tfar, entry4);
      ASSERT_EQ(kept4, kept[w]) << "a block of 4 lanes, width " << widths[w];
      ASSERT_EQ(std::memcmp(entry4, entry[w], n * sizeof(float)), 0) << "a block of 4 lanes, width " << widths[w];
    }
    for (std::size_t k = 0; k < tubes.size(); ++k) {
      TubeletHit h;
      const bool hit = intersect_tubelet_exact(tubes[k], r.org, r.dir, r.tnear, r.tfar, h);
      for (int w = 0; w < 3; ++w) {
        ASSERT_FALSE(hit && !((kept[w] >> k) & 1u))
            << "lane " << k << ", width " << widths[w] << ": a hit at t " << h.t << " rejected";
        ASSERT_FALSE(hit && h.t < entry[w][k])
            << "lane " << k << ", width " << widths[w] << ": a hit at t " << h.t << " before its entry " << entry[w][k];
      }
      const bool dropped = !((kept[0] >> k) & 1u);
      ++tally.tests;
      tally.hits += hit;
      tally.misses += !hit;
      tally.rejected += dropped;
      tally.differ_from_scalar += dropped != tubelet_detail::surely_missed(tubes[k], r.org, r.dir, r.tnear, r.tfar);
    }
  }
}

// The stability families (radius ratios to 10⁴, eccentricities to 10³, centres 10⁵ out, lengths
// 10⁻³ to 10³, grazing rays, rays along the axis, rays from the surface): chains of 1 to 8 of a
// family's tubelets, each of their rays against every lane.
TEST(ChainReject, KeepsEveryLaneTheExactKernelHitsOnTheStabilityFamilies) {
  Tally tally;
  std::mt19937_64 rng(test_seed());
  for (const stability::Family family : stability::all_families()) {
    const auto cases = stability::make_family(family, 12000, test_seed() + unsigned(family));
    for (std::size_t i = 0; i < cases.size();) {
      const std::size_t n = std::min<std::size_t>(1 + rng() % kChainLanes, cases.size() - i);
      std::vector<Tubelet> tubes;
      std::vector<stability::RayCase> rays(cases.begin() + long(i), cases.begin() + long(i + n));
      for (const auto& c : rays) tubes.push_back(c.tubelet);
      check_chain(tubes, rays, tally);
      if (HasFatalFailure()) return;
      i += n;
    }
  }
  RecordProperty("rejected_share_of_misses", std::to_string(double(tally.rejected) / double(tally.misses)));
  EXPECT_GT(tally.hits, 30000u);
  EXPECT_GT(tally.rejected, tally.misses / 2);
  // The same arithmetic lane by lane; only contraction into FMA and the order of the margin's
  // terms differ, which moves a decision only within float rounding of the padded bound.
  EXPECT_LE(tally.differ_from_scalar, tally.tests / 10000) << "of " << tally.tests;
}

// Chains as the renderer makes them, the consecutive tubelets of one bent element in miter and
// round joints, with rays aimed into their boxes and rays from points on them (shadow rays).
TEST(ChainReject, KeepsEveryLaneTheExactKernelHitsAlongBentElements) {
  Tally tally;
  std::mt19937_64 rng(test_seed() + 1);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  for (int n = 0; n < 60; ++n) {
    TubeletSettings s;
    s.joints = n % 2 ? JointMode::round : JointMode::miter;
    const double bend = 2.5 * u(rng), r1 = 0.5 + 2 * u(rng), r2 = r1 / (1 + 19 * u(rng)), L = (3 + 20 * u(rng)) * r1;
    const Vec3d far = (n % 3 == 0 ? 1e4 : 1.0) * Vec3d{g(rng), g(rng), g(rng)};
    std::vector<Tubelet> tubes;
    append_tubelets(
        element_along(1,
                      {far + Vec3d{-L, 0.3 * L, 0.2 * L}, far, far + Vec3d{L * std::cos(bend), L * std::sin(bend), 0.5 * L},
                       far + Vec3d{L, 2 * L, -L}},
                      {std::numbers::pi * u(rng), 0.1, 0.15, 0.3}, {r1, 1.3 * r1, r1, 0.8 * r1}, {r2, r2, 1.2 * r2, r2}),
        0, s, tubes);
    for (std::size_t first = 0; first < tubes.size(); first += kChainLanes) {
      const std::vector<Tubelet> chain(tubes.begin() + long(first),
                                       tubes.begin() + long(std::min(first + kChainLanes, tubes.size())));
      Box3f box = tubelet_bounds(chain.front());
      for (const Tubelet& tb : chain) box = box_union(box, tubelet_bounds(tb));
      const Vec3d lo(box.lo), ext = Vec3d(box.hi) - lo;
      std::vector<stability::RayCase> rays;
      for (int r = 0; r < 300; ++r) {
        const Vec3d aim{lo.x + u(rng) * ext.x, lo.y + u(rng) * ext.y, lo.z + u(rng) * ext.z};
        const Vec3d d = normalize(Vec3d{g(rng), g(rng), g(rng)});
        if (r % 2) rays.push_back({{}, Vec3f(aim - 2 * length(ext) * d), Vec3f(d), 0.0f, kInf});
        else rays.push_back({{}, Vec3f(aim), Vec3f(d), 1e-4f, float(length(ext))});  // from inside the box
      }
      check_chain(chain, rays, tally);
      if (HasFatalFailure()) return;
    }
  }
  EXPECT_GT(tally.hits, 20000u);
  EXPECT_GT(tally.rejected, tally.misses / 2);
  EXPECT_LE(tally.differ_from_scalar, tally.tests / 10000) << "of " << tally.tests;
}

// A ray along the axis of a straight tube meets every tubelet; a chain of n keeps n lanes, no
// more, whatever the vector width.
TEST(ChainReject, KeepsExactlyTheLanesOfTheChain) {
  std::vector<Tubelet> tubes;
  for (int k = 0; k < int(kChainLanes); ++k)
    tubes.push_back(make_tubelet({double(k), 0, 0}, {1, 0, 0}, {0, 1, 0}, 1, 0.5, 0.4, ellipse_form(0, 0.5, 0.4), 0, 1, 0));
  auto check = [&](auto chain, unsigned n) {
    for (unsigned k = 0; k < n; ++k) chain.set(k, tubes[k]);
    float entry[kChainLanes];
    EXPECT_EQ(chain_maybe_hit(chain, n, false, {-5, 0.1f, 0.05f}, {1, 0, 0}, 0, kInf, entry), (1u << n) - 1u) << n;
    // Across the tube at x = 2.5: only the tubelet there.
    EXPECT_EQ(chain_maybe_hit(chain, n, false, {2.5f, -5, 0}, {0, 1, 0}, 0, kInf, entry), n > 2 ? 4u : 0u) << n;
    // Short of the tube: none.
    EXPECT_EQ(chain_maybe_hit(chain, n, false, {2.5f, -5, 0}, {0, 1, 0}, 0, 1, entry), 0u) << n;
  };
  for (unsigned n = 1; n <= kChainLanes; ++n) check(ChainReject<kChainLanes>(), n);
  for (unsigned n = 1; n <= kShortChainLanes; ++n) check(ChainReject<kShortChainLanes>(), n);
  EXPECT_EQ(sizeof(ChainReject<kShortChainLanes>), 224u);
  EXPECT_EQ(sizeof(ChainReject<kChainLanes>), 448u);
  const unsigned width = chain_vector_lanes();
  EXPECT_TRUE(width == 1 || width == 4 || width == 8) << width;
  RecordProperty("vector_lanes", std::to_string(width));
}

}  // namespace
}  // namespace de
