#include "core/geometry/chain_reject.h"

#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace de {

namespace hn = hwy::HWY_NAMESPACE;

namespace {

float sum_of_magnitudes(const Vec3f& v) { return std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z); }

template <unsigned kLanes>
void set_lane(ChainReject<kLanes>& c, unsigned k, const Tubelet& tb) {
  const Vec3f* frame[3] = {&tb.c0, &tb.u1, &tb.t};
  float(*to[3])[kLanes] = {c.c0, c.u1, c.t};
  for (int f = 0; f < 3; ++f) {
    to[f][0][k] = frame[f]->x;
    to[f][1][k] = frame[f]->y;
    to[f][2][k] = frame[f]->z;
  }
  c.length[k] = tb.length;
  c.vmin[k] = tb.vmin;
  c.vmax[k] = tb.vmax;
  c.radius_bound[k] = tb.radius_bound;
  c.joint_radius[k] = tb.joint.present() ? std::max(tb.joint.a, tb.joint.c) : 0.0f;
}

}  // namespace

template <unsigned kLanes>
void ChainReject<kLanes>::set(unsigned k, const Tubelet& tb) {
  if (k == 0)
    for (unsigned j = 0; j < kLanes; ++j) set_lane(*this, j, tb);
  else set_lane(*this, k, tb);
}

unsigned chain_vector_lanes() { return unsigned(hn::Lanes(hn::CappedTag<float, kChainLanes>())); }

namespace {

// surely_missed (tubelet_intersect.h), step by step, for the chain's lanes in vectors of at
// most kWidth lanes.
template <std::size_t kWidth, unsigned kLanes>
std::uint32_t maybe_hit(const ChainReject<kLanes>& c, unsigned count, bool any_joint, const Vec3f& org, const Vec3f& dir,
                        float tnear, float tfar, float entry[kChainLanes]) {
  const hn::CappedTag<float, std::min<std::size_t>(kWidth, kLanes)> d;
  using V = hn::Vec<decltype(d)>;
  const unsigned width = unsigned(hn::Lanes(d));
  const V ox = hn::Set(d, org.x), oy = hn::Set(d, org.y), oz = hn::Set(d, org.z);
  const V dx = hn::Set(d, dir.x), dy = hn::Set(d, dir.y), dz = hn::Set(d, dir.z);
  const V org_magnitude = hn::Set(d, sum_of_magnitudes(org)), ray_tnear = hn::Set(d, tnear), ray_tfar = hn::Set(d, tfar);
  std::uint32_t keep = 0;
  for (unsigned k = 0; k < kLanes; k += width) {
    auto load = [&](const float* lanes) { return hn::Load(d, lanes + k); };
    auto dot = [](V x, V y, V z, V vx, V vy, V vz) { return hn::MulAdd(x, vx, hn::MulAdd(y, vy, z * vz)); };
    // The frame, u2 = t × u1.
    const V cx = load(c.c0[0]), cy = load(c.c0[1]), cz = load(c.c0[2]);
    const V ax = load(c.u1[0]), ay = load(c.u1[1]), az = load(c.u1[2]);
    const V tx = load(c.t[0]), ty = load(c.t[1]), tz = load(c.t[2]);
    const V bx = hn::MulSub(ty, az, tz * ay), by = hn::MulSub(tz, ax, tx * az), bz = hn::MulSub(tx, ay, ty * ax);
    // The ray in the tubelet's frame.
    const V rx = ox - cx, ry = oy - cy, rz = oz - cz;
    const V hx = dot(rx, ry, rz, ax, ay, az), hy = dot(rx, ry, rz, bx, by, bz), f = dot(rx, ry, rz, tx, ty, tz);
    const V gx = dot(dx, dy, dz, ax, ay, az), gy = dot(dx, dy, dz, bx, by, bz), e = dot(dx, dy, dz, tx, ty, tz);
    const V gg = hn::MulAdd(gx, gx, gy * gy), dd = hn::MulAdd(e, e, gg);
    const V L = load(c.length), vlo = load(c.vmin), vhi = load(c.vmax), R0 = load(c.radius_bound), joint = load(c.joint_radius);
    const V magnitude = hn::Abs(cx) + hn::Abs(cy) + hn::Abs(cz) + L + hn::Abs(vlo) + hn::Abs(vhi) + R0 + hn::Set(d, 2.0f) * joint;
    const V m = hn::Set(d, 1e-5f) * (org_magnitude + magnitude + hn::Abs(rx) + hn::Abs(ry) + hn::Abs(rz));
    // A ray nearly along the axis is kept.
    auto kept = hn::Not(gg > hn::Set(d, 1e-4f) * dd);
    // So is a ray through a round joint's bounding sphere.
    if (any_joint) {
      const V hz = f - L, tj = hn::Neg(hn::MulAdd(hx, gx, hn::MulAdd(hy, gy, hz * e))) / dd;
      const V qx = hn::MulAdd(tj, gx, hx), qy = hn::MulAdd(tj, gy, hy), qz = hn::MulAdd(tj, e, hz);
      const V rs = joint + m;
      kept = hn::Or(kept, hn::And(joint > hn::Zero(d), hn::Not(hn::MulAdd(qx, qx, hn::MulAdd(qy, qy, qz * qz)) > rs * rs)));
    }
    // The others: the bounding cylinder's interval, padded, against the slab.
    const V R = R0 + m;
    const V tc = hn::Neg(hn::MulAdd(hx, gx, hy * gy)) / gg;
    const V px = hn::MulAdd(tc, gx, hx), py = hn::MulAdd(tc, gy, hy);
    const V miss2 = R * R - hn::MulAdd(px, px, py * py);
    const V half = hn::Sqrt(hn::ZeroIfNegative(miss2) / gg), pad = m / hn::Sqrt(dd);
    const V t0 = hn::Max(tc - half - pad, ray_tnear - pad), t1 = hn::Min(tc + half + pad, ray_tfar + pad);
    const V va = hn::MulAdd(t0, e, f), vb = hn::MulAdd(t1, e, f);
    const auto missed =
        hn::Or(hn::Or(miss2 < hn::Zero(d), hn::Not(t0 <= t1)), hn::Or(hn::Max(va, vb) < vlo - m, hn::Min(va, vb) > vhi + m));
    // surely_missed with tfar lowered to t rejects when t0 > t + pad.
    hn::StoreU(hn::IfThenElse(kept, hn::Set(d, -std::numeric_limits<float>::infinity()), t0 - pad), d, entry + k);
    std::uint8_t bits[8] = {};
    hn::StoreMaskBits(d, hn::Or(kept, hn::Not(missed)), bits);
    keep |= std::uint32_t(bits[0]) << k;
  }
  return keep & ((1u << count) - 1u);
}

}  // namespace

template <unsigned kLanes>
std::uint32_t chain_maybe_hit(const ChainReject<kLanes>& c, unsigned count, bool any_joint, const Vec3f& org, const Vec3f& dir,
                              float tnear, float tfar, float entry[kChainLanes]) {
  return maybe_hit<kLanes>(c, count, any_joint, org, dir, tnear, tfar, entry);
}

template <unsigned kLanes>
std::uint32_t chain_maybe_hit_at_width(unsigned width, const ChainReject<kLanes>& c, unsigned count, bool any_joint,
                                       const Vec3f& org, const Vec3f& dir, float tnear, float tfar, float entry[kChainLanes]) {
  switch (width) {
    case 1: return maybe_hit<1>(c, count, any_joint, org, dir, tnear, tfar, entry);
    case 4: return maybe_hit<4>(c, count, any_joint, org, dir, tnear, tfar, entry);
    default: return maybe_hit<kChainLanes>(c, count, any_joint, org, dir, tnear, tfar, entry);
  }
}

template struct ChainReject<kChainLanes>;
template struct ChainReject<kShortChainLanes>;
template std::uint32_t chain_maybe_hit(const ChainReject<kChainLanes>&, unsigned, bool, const Vec3f&, const Vec3f&, float, float,
                                       float*);
template std::uint32_t chain_maybe_hit(const ChainReject<kShortChainLanes>&, unsigned, bool, const Vec3f&, const Vec3f&, float,
                                       float, float*);
template std::uint32_t chain_maybe_hit_at_width(unsigned, const ChainReject<kChainLanes>&, unsigned, bool, const Vec3f&,
                                                const Vec3f&, float, float, float*);
template std::uint32_t chain_maybe_hit_at_width(unsigned, const ChainReject<kShortChainLanes>&, unsigned, bool, const Vec3f&,
                                                const Vec3f&, float, float, float*);

}  // namespace de
