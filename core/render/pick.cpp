#include "core/render/pick.h"

#include "core/render/primary_ray.h"

namespace de {

std::optional<PickResult> pick(const RenderScene& scene, const Camera& camera, int width, int height, double x, double y,
                               const std::optional<PlaneBand>& clip) {
  const CameraRays rays(camera, width, height, scene.origin());
  RTCRayHit rh = primary_ray(rays, float(x), float(y));
  if (clip && !clip_ray(rh.ray, clip->shifted(scene.origin()))) return std::nullopt;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect1(scene.handle(), &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const HitSource src = scene.source(rh.hit.primID);
  const Vec3f d{rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z};
  float t = rh.ray.tfar;
  Vec3f ng{rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  cap_at_cut(clip, rh.ray.tnear, d, t, ng);
  const Vec3d local = Vec3d(rays.origin()) + double(t) * Vec3d(d);
  return PickResult{scene.elements()[src.element].id, src.segment, scene.origin() + local, t * length(d)};
}

}  // namespace de
