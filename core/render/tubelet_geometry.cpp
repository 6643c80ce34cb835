#include "core/render/tubelet_geometry.h"

#include <algorithm>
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

TubeletGeometry::TubeletGeometry(const EmbreeDevice& device, std::vector<Tubelet> tubelets, unsigned leaf_tubelets)
    : tubelets_(std::move(tubelets)) {
  if (leaf_tubelets < 1 || leaf_tubelets > kMaxLeafTubelets)
    throw std::invalid_argument("tubelets per leaf must be in [1, " + std::to_string(kMaxLeafTubelets) + "], not " +
                                std::to_string(leaf_tubelets));
  for (std::uint32_t i = 0; i < tubelets_.size(); ++i) {
    const bool continues = !leaves_.empty() && leaves_.back().count < leaf_tubelets &&
                           tubelets_[leaves_.back().first].element == tubelets_[i].element;
    if (continues) ++leaves_.back().count;
    else leaves_.push_back({i, 1});
  }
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

void TubeletGeometry::bounds(const RTCBoundsFunctionArguments* args) {
  const auto* self = static_cast<const TubeletGeometry*>(args->geometryUserPtr);
  const Leaf& leaf = self->leaves_[args->primID];
  Box3f b = tubelet_bounds(self->tubelets_[leaf.first]);
  for (std::uint32_t j = leaf.first + 1; j < leaf.first + leaf.count; ++j) {
    const Box3f t = tubelet_bounds(self->tubelets_[j]);
    b.lo = {std::min(b.lo.x, t.lo.x), std::min(b.lo.y, t.lo.y), std::min(b.lo.z, t.lo.z)};
    b.hi = {std::max(b.hi.x, t.hi.x), std::max(b.hi.y, t.hi.y), std::max(b.hi.z, t.hi.z)};
  }
  *args->bounds_o = {b.lo.x, b.lo.y, b.lo.z, 0.0f, b.hi.x, b.hi.y, b.hi.z, 0.0f};
}

// Tests every valid lane and fills `candidate` (lanes that hit get filter_valid = −1 and their
// tfar set to the hit, as filters expect); returns whether any lane hit.
template <class Args>
bool TubeletGeometry::test_lanes(const Args* args, unsigned primID, const int* valid, RTCRayN* rays, RTCHitN* hits,
                                 HitPacket& candidate, Lanes& lanes, KernelCalls& calls) const {
  const Tubelet& tb = tubelets_[primID];
  const unsigned N = args->N;
  bool any = false;
  for (unsigned i = 0; i < N; ++i) {
    lanes.filter_valid[i] = 0;
    lanes.had_candidate[i] = false;
    if (valid[i] != -1) continue;
    ++calls.tested;
    RayLane r = read_lane(rays, N, i);
    // Ties: a hit at the ray's tfar replaces the hit there when it comes from a lower tubelet
    // index, so that which of two tubelets meeting at one point wins does not depend on the
    // order Embree visits them in (single rays, packets and each ISA visit them differently).
    // Occlusion needs no winner.
    const bool ties_win = hits && RTCHitN_geomID(hits, N, i) == unsigned(args->geomID) && primID < RTCHitN_primID(hits, N, i) &&
                          r.tfar < std::numeric_limits<float>::infinity();
    const float tfar = r.tfar;
    if (ties_win) r.tfar = std::nextafter(r.tfar, std::numeric_limits<float>::infinity());
    // Step 0 (float) first; the double kernel only for the rays it cannot reject.
    if (tubelet_detail::surely_missed(tb, r.org, r.dir, r.tnear, r.tfar)) continue;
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
  for (std::uint32_t j = leaf.first; j < leaf.first + leaf.count; ++j) {
    HitPacket candidate;
    Lanes lanes;
    if (!self->test_lanes(args, j, args->valid, rays, hits, candidate, lanes, calls)) continue;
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
  for (std::uint32_t j = leaf.first; j < leaf.first + leaf.count && open > 0; ++j) {
    HitPacket candidate;
    Lanes lanes;
    if (!self->test_lanes(args, j, valid, rays, nullptr, candidate, lanes, calls)) continue;
    RTCFilterFunctionNArguments fargs{lanes.filter_valid, args->geometryUserPtr, args->context, rays, candidate.get(), N};
    rtcFilterOcclusion(args, &fargs);
    for (unsigned i = 0; i < N; ++i) {
      if (!lanes.had_candidate[i]) continue;
      const bool accepted = lanes.filter_valid[i] == -1;
      // Embree's convention for an occluded ray: tfar = −∞.
      RTCRayN_tfar(rays, N, i) = accepted ? -std::numeric_limits<float>::infinity() : lanes.old_tfar[i];
      if (accepted) {
        valid[i] = 0;
        --open;
      }
    }
  }
  if (self->counting_) self->add_counts(calls);
}

}  // namespace de
