// The ray a pixel position shoots, as Embree takes it: built here for the renderer's single
// rays and for picking, so that "what is under this pixel" is what the image shows there.
// Directions go to the image plane at distance 1 (not unit length): a hit's distance from the
// camera is then t·|d|.
#pragma once

#include <embree3/rtcore.h>

#include <algorithm>
#include <limits>
#include <optional>

#include "core/geometry/spatial_region.h"
#include "core/render/camera.h"

namespace de {

inline RTCRay embree_ray(const Vec3f& o, const Vec3f& d, float tfar) {
  RTCRay r{};
  r.org_x = o.x; r.org_y = o.y; r.org_z = o.z;
  r.dir_x = d.x; r.dir_y = d.y; r.dir_z = d.z;
  r.tnear = 0;
  r.tfar = tfar;
  r.mask = 0xFFFFFFFFu;
  r.flags = 0;
  r.time = 0;
  return r;
}

// The primary ray through image position (x, y), ready for rtcIntersect1.
inline RTCRayHit primary_ray(const CameraRays& rays, float x, float y) {
  RTCRayHit rh;
  rh.ray = embree_ray(rays.origin(), rays.plane_direction(x, y), std::numeric_limits<float>::infinity());
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  return rh;
}

// Cuts the ray's [tnear, tfar] to where it lies in the clipping band (given in the scene's local
// frame); false when nothing of it is left, and the ray is then not to be traced. Clipping the
// ray, not the elements, cuts open the elements the band crosses.
inline bool clip_ray(float& tnear, float& tfar, const Vec3f& o, const Vec3f& d, const std::optional<PlaneBand>& clip) {
  if (!clip) return true;
  const RayInterval in = ray_band_interval(Vec3d(o), Vec3d(d), *clip);
  tnear = std::max(tnear, float(in.t0));
  tfar = std::min(tfar, float(in.t1));
  return tnear <= tfar;
}
inline bool clip_ray(RTCRay& r, const std::optional<PlaneBand>& clip) {
  return clip_ray(r.tnear, r.tfar, {r.org_x, r.org_y, r.org_z}, {r.dir_x, r.dir_y, r.dir_z}, clip);
}

// A cut face: a ray that starts where the clipping band begins (tnear > 0) and first meets an
// element's wall from inside started within that element, so it shows the element's cross
// section there: the hit moves to tnear, on the band's plane, with the plane's normal. Elements
// then look solid where they are cut, and the section's shape is seen. Returns whether it did.
inline bool cap_at_cut(const std::optional<PlaneBand>& clip, float tnear, const Vec3f& dir, float& t, Vec3f& ng) {
  if (!clip || !(tnear > 0) || !(dot(ng, dir) > 0)) return false;
  t = tnear;
  ng = Vec3f(clip->normal);
  return true;
}

}  // namespace de
