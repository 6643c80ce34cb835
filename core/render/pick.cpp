#include "core/render/pick.h"

#include "core/render/primary_ray.h"

#include <stdexcept>
#include <string>

namespace de {

std::optional<PickResult> pick(const RenderScene& scene, const Camera& camera, int width, int height, double x, double y,
                               const std::optional<PlaneBand>& clip) {
  if (const std::string bad = check_camera(camera); !bad.empty()) throw std::invalid_argument(bad);
  if (!(width > 0 && height > 0)) throw std::invalid_argument("pick: the image size must be positive");
  const CameraRays rays(camera, width, height, scene.origin());
  RTCRayHit rh = primary_ray(rays, float(x), float(y));
  const std::optional<PlaneBand> band = clip ? std::optional(clip->shifted(scene.origin())) : std::nullopt;
  if (!fits_embree(rays.origin(), {rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z}) || !clip_ray(rh.ray, band)) return std::nullopt;
  const Vec3f o = rays.origin(), d{rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z};
  float t = rh.ray.tnear;
  unsigned prim = 0;
  if (const std::optional<SolidPoint> cut = cut_face(scene, band, o, d, rh.ray.tnear)) {
    prim = cut->prim;
  } else {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(scene.handle(), &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    t = rh.ray.tfar;
    prim = rh.hit.primID;
  }
  const HitSource src = scene.source(prim);
  const Vec3d local = Vec3d(o) + double(t) * Vec3d(d);
  return PickResult{scene.elements()[src.element].id, src.segment, scene.origin() + local, t * length(d)};
}

}  // namespace de
