// The ray a pixel position shoots, as Embree takes it: built here for the renderer's single
// rays and for picking, so that "what is under this pixel" is what the image shows there.
// Directions go to the image plane at distance 1 (not unit length): a hit's distance from the
// camera is then t·|d|.
#pragma once

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/geometry/spatial_region.h"
#include "core/render/camera.h"
#include "core/render/render_scene.h"

namespace de {

// Embree aborts on a ray whose origin or direction has a component beyond about 1.8·10¹⁸ (its
// ray.valid()). The data's and the camera's bounds (kMaxCoordinate, kMaxCameraCoordinate) keep
// every ray far inside; this is the last guard before Embree, and a ray failing it is a miss.
inline constexpr float kMaxRayComponent = 1e17f;
inline bool fits_embree(const Vec3f& o, const Vec3f& d) {
  auto in = [](float x) { return std::fabs(x) <= kMaxRayComponent; };  // false for NaN too
  return in(o.x) && in(o.y) && in(o.z) && in(d.x) && in(d.y) && in(d.z);
}

inline RTCRay embree_ray(const Vec3f& o, const Vec3f& d, float tfar) {
  RTCRay r{};
  r.org_x = o.x;
  r.org_y = o.y;
  r.org_z = o.z;
  r.dir_x = d.x;
  r.dir_y = d.y;
  r.dir_z = d.z;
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
  return tnear <= tfar && tnear < std::numeric_limits<float>::infinity();
}
inline bool clip_ray(RTCRay& r, const std::optional<PlaneBand>& clip) {
  return clip_ray(r.tnear, r.tfar, {r.org_x, r.org_y, r.org_z}, {r.dir_x, r.dir_y, r.dir_z}, clip);
}

// A cut face: a ray that the clipping band cuts at its start (tnear > 0), and whose first point
// there lies inside an element, shows the element's cross section at that point, on the band's
// plane with the plane's normal: elements look solid where they are cut. Decided by the point
// (RenderScene::solid_at), not by what the ray meets next: the inner faces between tubelets
// and overlapping neighbours made that depend on the order Embree visits them in. The ray is
// then not traced.
inline std::optional<SolidPoint> cut_face(const RenderScene& scene, const std::optional<PlaneBand>& clip, const Vec3f& o,
                                          const Vec3f& d, float tnear) {
  if (!clip || !(tnear > 0)) return std::nullopt;
  return scene.solid_at(Vec3d(o) + double(tnear) * Vec3d(d));
}

}  // namespace de
