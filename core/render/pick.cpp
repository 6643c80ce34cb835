#include "core/render/pick.h"

#include "core/render/primary_ray.h"

namespace de {

std::optional<PickResult> pick(const RenderScene& scene, const Camera& camera, int width, int height, double x, double y) {
  const CameraRays rays(camera, width, height);
  RTCRayHit rh = primary_ray(rays, float(x), float(y));
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect1(scene.handle(), &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const HitSource src = scene.source(rh.hit.primID);
  const Vec3f d{rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z};
  return PickResult{scene.elements()[src.element].id, src.segment, rays.origin() + rh.ray.tfar * d,
                    rh.ray.tfar * length(d)};
}

}  // namespace de
