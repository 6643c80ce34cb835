#include "core/render/tubelet_geometry.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/geometry/tubelet_intersect.h"

namespace de {

namespace {

struct RayLane {
  Vec3f org, dir;
  float tnear, tfar;
};

RayLane read_lane(RTCRayN* rays, unsigned N, unsigned i) {
  return {{RTCRayN_org_x(rays, N, i), RTCRayN_org_y(rays, N, i), RTCRayN_org_z(rays, N, i)},
          {RTCRayN_dir_x(rays, N, i), RTCRayN_dir_y(rays, N, i), RTCRayN_dir_z(rays, N, i)},
          RTCRayN_tnear(rays, N, i),
          RTCRayN_tfar(rays, N, i)};
}

void write_hit(RTCHitN* hits, unsigned N, unsigned i, const TubeletHit& h, const Tubelet& tb, unsigned primID, unsigned geomID,
               const RTCIntersectContext* context) {
  RTCHitN_Ng_x(hits, N, i) = h.normal.x;
  RTCHitN_Ng_y(hits, N, i) = h.normal.y;
  RTCHitN_Ng_z(hits, N, i) = h.normal.z;
  RTCHitN_u(hits, N, i) = tb.pair_position(h.v);
  RTCHitN_v(hits, N, i) = h.cap ? 1.0f : 0.0f;
  RTCHitN_primID(hits, N, i) = primID;
  RTCHitN_geomID(hits, N, i) = geomID;
  for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l) RTCHitN_instID(hits, N, i, l) = context->instID[l];
}

// std::nextafter(x, +∞), inline for the positive distances of rays (libm's is a call).
float next_float_up(float x) {
  if (!(x > 0.0f && x < std::numeric_limits<float>::infinity())) return std::nextafter(x, std::numeric_limits<float>::infinity());
  return std::bit_cast<float>(std::bit_cast<std::uint32_t>(x) + 1u);
}

void copy_hit_lane(RTCHitN* to, RTCHitN* from, unsigned N, unsigned i) {
  RTCHitN_Ng_x(to, N, i) = RTCHitN_Ng_x(from, N, i);
  RTCHitN_Ng_y(to, N, i) = RTCHitN_Ng_y(from, N, i);
  RTCHitN_Ng_z(to, N, i) = RTCHitN_Ng_z(from, N, i);
  RTCHitN_u(to, N, i) = RTCHitN_u(from, N, i);
  RTCHitN_v(to, N, i) = RTCHitN_v(from, N, i);
  RTCHitN_primID(to, N, i) = RTCHitN_primID(from, N, i);
  RTCHitN_geomID(to, N, i) = RTCHitN_geomID(from, N, i);
  for (unsigned l = 0; l < RTC_MAX_INSTANCE_LEVEL_COUNT; ++l) RTCHitN_instID(to, N, i, l) = RTCHitN_instID(from, N, i, l);
}

}  // namespace

TubeletGeometry::TubeletGeometry(const EmbreeDevice& device, TubeletArray tubelets, unsigned leaf_tubelets,
                                 float chain_area_ratio)
    : tubelets_(std::move(tubelets)) {
  if (leaf_tubelets < 1 || leaf_tubelets > kMaxLeafTubelets)
    throw std::invalid_argument("tubelets per leaf must be in [1, " + std::to_string(kMaxLeafTubelets) + "], not " +
                                std::to_string(leaf_tubelets));
  if (!(chain_area_ratio >= 0)) throw std::invalid_argument("the chain area ratio must be a number >= 0");
  // A tubelet joins the leaf before it (of its element, with room left) only where the union
  // box's surface area (which a ray's chance of entering a box goes with) is at most
  // chain_area_ratio of the leaf's box and its own together: a tubelet whose box lies mostly
  // within the leaf's chains; one that would enlarge it, so that rays missing both would enter
  // it and pay the leaf's test for nothing, starts a leaf of its own. Thick, overlapping
  // tubelets chain; thin ones crossing space diagonally stay apart.
  // Every tubelet's box is computed once, in parallel up front (the merge below runs on one
  // thread); the leaves' boxes are held for Embree's bounds callback until the scene is built.
  std::vector<Box3f> boxes(tubelets_.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, boxes.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) boxes[i] = tubelet_bounds(tubelets_[i]);
  });
  if (leaf_tubelets == 1) {  // leaves of one: nothing to compare
    leaves_.resize(tubelets_.size());
    for (std::uint32_t i = 0; i < tubelets_.size(); ++i) leaves_[i] = {i, 1};
    leaf_boxes_ = std::move(boxes);
  } else {
    for (std::uint32_t i = 0; i < tubelets_.size(); ++i) {
      const Box3f& box = boxes[i];
      const bool continues = !leaves_.empty() && leaves_.back().count < leaf_tubelets &&
                             tubelets_[leaves_.back().first].element == tubelets_[i].element &&
                             surface_area(box_union(leaf_boxes_.back(), box)) <=
                                 chain_area_ratio * (surface_area(leaf_boxes_.back()) + surface_area(box));
      if (continues) {
        ++leaves_.back().count;
        leaf_boxes_.back() = box_union(leaf_boxes_.back(), box);
      } else {
        leaves_.push_back({i, 1});
        leaf_boxes_.push_back(box);
      }
    }
    leaves_.shrink_to_fit();
  }
  std::uint32_t chains = 0, short_chains = 0;
  for (Leaf& leaf : leaves_)
    if (leaf.count > kShortChainLanes) leaf.chain = chains++;
    else if (leaf.count > 1) leaf.chain = short_chains++;
  chains_.resize(chains);
  short_chains_.resize(short_chains);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves_.size()), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t l = r.begin(); l != r.end(); ++l) {
      Leaf& leaf = leaves_[l];
      if (leaf.count == 1) continue;  // leaves of one keep the scalar reject
      for (unsigned k = 0; k < leaf.count; ++k) {
        const Tubelet& tb = tubelets_[leaf.first + k];
        if (leaf.count > kShortChainLanes) chains_[leaf.chain].set(k, tb);
        else short_chains_[leaf.chain].set(k, tb);
        leaf.any_joint = leaf.any_joint || tb.joint.present();
      }
    }
  });
  geometry_ = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_USER);
  device.check("creating the tubelet geometry");
  rtcSetGeometryUserPrimitiveCount(geometry_, unsigned(leaves_.size()));
  rtcSetGeometryUserData(geometry_, this);
  rtcSetGeometryBoundsFunction(geometry_, &TubeletGeometry::bounds, this);
  rtcSetGeometryIntersectFunction(geometry_, &TubeletGeometry::intersect);
  rtcSetGeometryOccludedFunction(geometry_, &TubeletGeometry::occluded);
  rtcCommitGeometry(geometry_);
  device.check("committing the tubelet geometry");
}

TubeletGeometry::~TubeletGeometry() { rtcReleaseGeometry(geometry_); }

Box3f TubeletGeometry::leaf_bounds(unsigned l) const {
  if (!leaf_boxes_.empty()) return leaf_boxes_[l];
  const Leaf& leaf = leaves_[l];
  Box3f b = tubelet_bounds(tubelets_[leaf.first]);
  for (std::uint32_t j = leaf.first + 1; j < leaf.first + leaf.count; ++j) b = box_union(b, tubelet_bounds(tubelets_[j]));
  return b;
}

void TubeletGeometry::bounds(const RTCBoundsFunctionArguments* args) {
  const Box3f b = static_cast<const TubeletGeometry*>(args->geometryUserPtr)->leaf_bounds(args->primID);
  *args->bounds_o = {b.lo.x, b.lo.y, b.lo.z, 0.0f, b.hi.x, b.hi.y, b.hi.z, 0.0f};
}

void TubeletGeometry::scene_built() { std::vector<Box3f>().swap(leaf_boxes_); }

// Tests every valid lane and fills `candidate` (lanes that hit get filter_valid = −1 and their
// tfar set to the hit, as filters expect); returns whether any lane hit.
template <class Args>
bool TubeletGeometry::test_lanes(const Args* args, unsigned primID, const int* valid, const ChainStep0* step0, unsigned k,
                                 RTCRayN* rays, RTCHitN* hits, HitPacket& candidate, Lanes& lanes, KernelCalls& calls) const {
  const Tubelet& tb = tubelets_[primID];
  const unsigned N = args->N;
  bool any = false;
  for (unsigned i = 0; i < N; ++i) {
    lanes.filter_valid[i] = 0;
    lanes.had_candidate[i] = false;
    if (valid[i] != -1) continue;
    RayLane r = read_lane(rays, N, i);
    // Ties: a hit at the ray's tfar replaces the hit there when it comes from a lower tubelet
    // index, so that which of two tubelets meeting at one point wins does not depend on the
    // order Embree visits them in (single rays, packets and each ISA visit them differently).
    // Occlusion needs no winner.
    const bool ties_win = hits && RTCHitN_geomID(hits, N, i) == unsigned(args->geomID) && primID < RTCHitN_primID(hits, N, i) &&
                          r.tfar < std::numeric_limits<float>::infinity();
    const float tfar = r.tfar;
    if (ties_win) r.tfar = next_float_up(r.tfar);
    // Step 0 (float) first; the double kernel only for the rays it cannot reject.
    if (!step0) {
      ++calls.tested;
      if (tubelet_detail::surely_missed(tb, r.org, r.dir, r.tnear, r.tfar)) continue;
    } else if (step0->entry[i][k] > r.tfar) {
      continue;  // shortened by a hit on an earlier tubelet of the leaf
    }
    ++calls.exact;
    TubeletHit h;
    if (!intersect_tubelet_exact(tb, r.org, r.dir, r.tnear, r.tfar, h)) continue;
    if (!(h.t < tfar || (ties_win && h.t == tfar))) continue;
    r.tfar = tfar;
    write_hit(candidate.get(), N, i, h, tb, primID, args->geomID, args->context);
    lanes.old_tfar[i] = r.tfar;
    RTCRayN_tfar(rays, N, i) = h.t;
    lanes.filter_valid[i] = -1;
    lanes.had_candidate[i] = true;
    any = true;
  }
  return any;
}

// The chain's float reject for every valid lane, with tfar one step up (as test_lanes widens it
// for ties), so that it drops no tubelet the exact kernel would be asked about.
template <class Args>
void TubeletGeometry::chain_step0(const Args* args, const int* valid, RTCRayN* rays, ChainStep0& step0,
                                  KernelCalls& calls) const {
  const Leaf& leaf = leaves_[args->primID];
  const unsigned N = args->N;
  auto reject = [&](const auto& chain) {
    for (unsigned i = 0; i < N; ++i) {
      step0.maybe[i] = 0;
      if (valid[i] != -1) continue;
      const RayLane r = read_lane(rays, N, i);
      step0.maybe[i] =
          chain_maybe_hit(chain, leaf.count, leaf.any_joint, r.org, r.dir, r.tnear, next_float_up(r.tfar), step0.entry[i]);
      calls.tested += leaf.count;
    }
  };
  if (leaf.count <= kShortChainLanes) reject(short_chains_[leaf.chain]);
  else reject(chains_[leaf.chain]);
}

bool TubeletGeometry::lanes_for(const std::uint32_t* maybe, unsigned k, unsigned N, int* valid) {
  bool any = false;
  for (unsigned i = 0; i < N; ++i) {
    valid[i] = (maybe[i] >> k) & 1u ? -1 : 0;
    any |= valid[i] == -1;
  }
  return any;
}

bool TubeletGeometry::contains(unsigned leaf, const Vec3d& p, unsigned& tubelet, float& u) const {
  const Leaf& l = leaves_[leaf];
  for (std::uint32_t j = l.first; j < l.first + l.count; ++j) {
    const Tubelet& tb = tubelets_[j];
    if (!tubelet_contains(tb, p)) continue;
    const double v = dot(p - Vec3d(tb.c0), Vec3d(tb.t));
    u = tb.pair_position(float(std::clamp(v, 0.0, double(tb.length))));
    tubelet = j;
    return true;
  }
  return false;
}

void TubeletGeometry::add_counts(const KernelCalls& c) const {
  KernelCalls& sum = calls_.local();
  sum.callbacks += c.callbacks;
  sum.tested += c.tested;
  sum.exact += c.exact;
}

TubeletGeometry::KernelCalls TubeletGeometry::kernel_calls() const {
  KernelCalls sum;
  for (const KernelCalls& c : calls_) {
    sum.callbacks += c.callbacks;
    sum.tested += c.tested;
    sum.exact += c.exact;
  }
  return sum;
}

void TubeletGeometry::reset_kernel_calls() {
  for (KernelCalls& c : calls_) c = {};
}

// A leaf's tubelets one after another, each as a primitive of its own would be: tested, its
// candidates passed through the filters, the accepted ones committed (so the next tubelet is
// tested against the shortened ray).
void TubeletGeometry::intersect(const RTCIntersectFunctionNArguments* args) {
  const auto* self = static_cast<const TubeletGeometry*>(args->geometryUserPtr);
  const unsigned N = args->N;
  RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, N);
  RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, N);
  const Leaf& leaf = self->leaves_[args->primID];
  KernelCalls calls;
  if (self->counting_)
    for (unsigned i = 0; i < N; ++i) calls.callbacks += args->valid[i] == -1;
  const bool chain = leaf.count > 1;
  ChainStep0 step0;
  if (chain) self->chain_step0(args, args->valid, rays, step0, calls);
  for (std::uint32_t j = leaf.first; j < leaf.first + leaf.count; ++j) {
    int valid[kMaxPacket];
    if (chain && !lanes_for(step0.maybe, j - leaf.first, N, valid)) continue;
    HitPacket candidate;
    Lanes lanes;
    if (!self->test_lanes(args, j, chain ? valid : args->valid, chain ? &step0 : nullptr, j - leaf.first, rays, hits, candidate,
                          lanes, calls))
      continue;
    RTCFilterFunctionNArguments fargs{lanes.filter_valid, args->geometryUserPtr, args->context, rays, candidate.get(), N};
    rtcFilterIntersection(args, &fargs);
    for (unsigned i = 0; i < N; ++i) {
      if (!lanes.had_candidate[i]) continue;
      if (lanes.filter_valid[i] == -1) copy_hit_lane(hits, candidate.get(), N, i);
      else RTCRayN_tfar(rays, N, i) = lanes.old_tfar[i];  // a filter rejected it
    }
  }
  if (self->counting_) self->add_counts(calls);
}

// As intersect, and a lane once occluded is done.
void TubeletGeometry::occluded(const RTCOccludedFunctionNArguments* args) {
  const auto* self = static_cast<const TubeletGeometry*>(args->geometryUserPtr);
  const unsigned N = args->N;
  RTCRayN* rays = args->ray;
  const Leaf& leaf = self->leaves_[args->primID];
  int valid[kMaxPacket];
  unsigned open = 0;
  for (unsigned i = 0; i < N; ++i) open += (valid[i] = args->valid[i]) == -1;
  KernelCalls calls;
  calls.callbacks = open;
  const bool chain = leaf.count > 1;
  ChainStep0 step0;
  if (chain) self->chain_step0(args, valid, rays, step0, calls);
  for (std::uint32_t j = leaf.first; j < leaf.first + leaf.count && open > 0; ++j) {
    int chain_valid[kMaxPacket];
    if (chain && !lanes_for(step0.maybe, j - leaf.first, N, chain_valid)) continue;
    HitPacket candidate;
    Lanes lanes;
    if (!self->test_lanes(args, j, chain ? chain_valid : valid, chain ? &step0 : nullptr, j - leaf.first, rays, nullptr,
                          candidate, lanes, calls))
      continue;
    RTCFilterFunctionNArguments fargs{lanes.filter_valid, args->geometryUserPtr, args->context, rays, candidate.get(), N};
    rtcFilterOcclusion(args, &fargs);
    for (unsigned i = 0; i < N; ++i) {
      if (!lanes.had_candidate[i]) continue;
      const bool accepted = lanes.filter_valid[i] == -1;
      // Embree's convention for an occluded ray: tfar = −∞.
      RTCRayN_tfar(rays, N, i) = accepted ? -std::numeric_limits<float>::infinity() : lanes.old_tfar[i];
      if (accepted) {
        valid[i] = 0;
        if (chain) step0.maybe[i] = 0;
        --open;
      }
    }
  }
  if (self->counting_) self->add_counts(calls);
}

}  // namespace de
