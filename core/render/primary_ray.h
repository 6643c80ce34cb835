// The ray a pixel position shoots, as Embree takes it: built here for the renderer's single
// rays and for picking, so that "what is under this pixel" is what the image shows there.
// Directions go to the image plane at distance 1 (not unit length): a hit's distance from the
// camera is then t·|d|.
#pragma once

#include <embree3/rtcore.h>

#include <limits>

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

}  // namespace de
