// Step 0 of the ray–tubelet test (tubelet_intersect.h, surely_missed) for a chain of up to
// kChainLanes tubelets at once: the float reject, lane by lane the same arithmetic and margins
// no smaller (the joint's share of the margin is 2·max(a, c) where it is a + c), on the
// tubelets' frames stored side by side (one array per quantity) so that one vector instruction
// serves every tubelet of the chain. Where the CPU has AVX2 or AVX-512 a chain is one 8-lane
// vector, with SSE two of 4: Highway picks the widest the build targets.
//
// It decides nothing on its own: a lane it keeps goes to the exact double kernel, as a ray that
// survives surely_missed does. It only has to keep every lane the exact kernel would hit
// (tests/unit: ChainReject.*).
#pragma once

#include <cstdint>

#include "core/geometry/tubelet.h"
#include "core/util/vec3.h"

namespace de {

inline constexpr unsigned kChainLanes = 8;  // the longest chain: one vector with AVX2 or AVX-512
// Chains of up to this many are held in blocks of this many lanes, half the bytes: most chains
// of a population of thin elements are that short.
inline constexpr unsigned kShortChainLanes = 4;

template <unsigned kLanes>
struct alignas(8 * kLanes) ChainReject {
  static_assert(kLanes == kChainLanes || kLanes == kShortChainLanes);
  // The frame and extent of each lane's tubelet (Tubelet's fields; u2 = t × u1 is recomputed,
  // within a few float ulps of the stored one, far inside the margin), the bounding cylinder's
  // radius and the round joint's bounding sphere (0: none). 14 floats a lane: 448 bytes (7
  // cache lines) for 8 lanes, 224 for 4. How many lanes hold tubelets, and whether any has a
  // round joint, the caller keeps (a leaf knows).
  float c0[3][kLanes], u1[3][kLanes], t[3][kLanes];
  float length[kLanes], vmin[kLanes], vmax[kLanes], radius_bound[kLanes];
  float joint_radius[kLanes];

  // Lane k becomes tubelet tb; lane 0 also fills the lanes past the chain's (so that they hold
  // numbers; they are never kept).
  void set(unsigned k, const Tubelet& tb);
};

// For the chain of `count` tubelets in lanes [0, count) (any_joint: some has a round joint; most
// chains have none, and their joint test is skipped):
// bit k set: the ray may hit lane k's tubelet in (tnear, tfar); clear: it surely misses it.
// entry[k]: for a kept lane, a distance before which the ray does not hit lane k's tubelet, so
// that a ray shortened below it (by a hit on another tubelet) surely misses it too; −∞ where
// the lane was kept without one (rays along the axis, through a joint's sphere). Lanes past
// the block's are left alone.
template <unsigned kLanes>
std::uint32_t chain_maybe_hit(const ChainReject<kLanes>& chain, unsigned count, bool any_joint, const Vec3f& org,
                              const Vec3f& dir, float tnear, float tfar, float entry[kChainLanes]);

// The vector width the build uses for a chain of 8 (8 with AVX2 or AVX-512, 4 with SSE, 1 scalar).
unsigned chain_vector_lanes();
// chain_maybe_hit in vectors of at most `width` lanes (1, 4 or 8): the steps an SSE or a scalar
// build takes, for the tests to run on any machine.
template <unsigned kLanes>
std::uint32_t chain_maybe_hit_at_width(unsigned width, const ChainReject<kLanes>& chain, unsigned count, bool any_joint,
                                       const Vec3f& org, const Vec3f& dir, float tnear, float tfar, float entry[kChainLanes]);

extern template struct ChainReject<kChainLanes>;
extern template struct ChainReject<kShortChainLanes>;

}  // namespace de
