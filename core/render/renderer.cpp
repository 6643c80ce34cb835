#include "core/render/renderer.h"

#include "core/render/denormal_mode.h"
#include "core/render/primary_ray.h"
#include "core/util/random.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>

namespace de {

namespace {

constexpr int kTile = 16;
constexpr int kPacket = 8;
constexpr float kInf = std::numeric_limits<float>::infinity();

// A cosine-weighted direction in the hemisphere around unit n (Malley's method).
Vec3f cosine_hemisphere(const Vec3f& n, float u1, float u2) {
  const float r = std::sqrt(u1), phi = 2 * std::numbers::pi_v<float> * u2;
  const Vec3f t = any_perpendicular(n), b = cross(n, t);
  return r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0f, 1 - u1)) * n;
}

struct FrameContext {
  const RenderScene& scene;
  const RenderSettings& s;
  CameraRays rays;
  ElementPalette palette;
  Vec3f light;
  float ao_distance;
  int frame;
  std::optional<PlaneBand> clip;  // the settings' band in the scene's local frame
};

// Whether an element lies on the ray before tfar; what the clipping band cuts away does not.
bool occluded(const FrameContext& fc, const Vec3f& o, const Vec3f& d, float tfar) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (!fits_embree(o, d)) return false;
  RTCRay r = embree_ray(o, d, tfar);
  if (!clip_ray(r, fc.clip)) return false;
  rtcOccluded1(fc.scene.handle(), &ctx, &r);
  return r.tfar < 0;
}

// Shades one primary hit (scivis: albedo × (ambient × AO visibility + diffuse × N·L × shadow)).
// Shadow and AO rays go one by one: traced as packets of 8 (rtcOccluded8) they cost more, since
// Embree calls a user geometry for every active lane of a packet that reaches a leaf, whether
// or not that lane's ray meets the box (GRF population: 18 → 30 kernel calls per hit pixel,
// 119 → 161 ms a frame; shadow rays alone: 20 calls, 123 ms).
Vec3f shade(const FrameContext& fc, const Vec3f& org, const Vec3f& dir, float t, const Vec3f& ng, const HitSource& src, float u,
            CounterRandom& rng, RayCounts& counts) {
  Vec3f n = normalize(ng);
  if (dot(n, dir) > 0) n = -n;  // seen from inside (through an open end): light the side we see
  const Vec3f p = org + t * dir + fc.scene.ray_epsilon() * n;
  float ambient = fc.s.ambient;
  if (fc.s.ao_samples > 0) {
    int open = 0;
    for (int i = 0; i < fc.s.ao_samples; ++i) {
      const float u1 = rng.next_float(), u2 = rng.next_float();
      ++counts.ao;
      if (!occluded(fc, p, cosine_hemisphere(n, u1, u2), fc.ao_distance)) ++open;
    }
    ambient *= float(open) / float(fc.s.ao_samples);
  }
  float direct = 0;
  const float ndotl = dot(n, fc.light);
  if (ndotl > 0) {
    direct = fc.s.diffuse * ndotl;
    if (fc.s.shadows) {
      ++counts.shadow;
      if (occluded(fc, p, fc.light, kInf)) direct = 0;
    }
  }
  return (ambient + direct) * fc.palette.at(src, u);
}

// The sample position of pixel (x, y) in this frame: the centre first, then jittered.
void pixel_position(int frame, int x, int y, CounterRandom& rng, float& px, float& py) {
  const float jx = frame == 0 ? 0.5f : rng.next_float(), jy = frame == 0 ? 0.5f : rng.next_float();
  px = float(x) + jx;
  py = float(y) + jy;
}

// Up to kPacket primary rays of one row of a tile, from column x0: where each is aimed, what the
// clipping band leaves of it, and what it hit.
struct PrimaryPacket {
  int lanes = 0;
  CounterRandom rng[kPacket];
  Vec3f dirs[kPacket];
  float px[kPacket], py[kPacket];
  bool traced[kPacket];  // handed to Embree (the band leaves part of it, it starts outside)
  float tnear[kPacket], tfar[kPacket];
  std::optional<SolidPoint> cut[kPacket];  // starts inside an element at the band: a cut face
  float t[kPacket], u[kPacket];
  Vec3f ng[kPacket];
  unsigned geom[kPacket], prim[kPacket];
};

// Step 1: each lane's sample position and direction; a ray the clipping band leaves nothing of
// is not traced, nor one that starts inside an element at the band (it shows a cut face there).
void aim_packet(const FrameContext& fc, bool needs_random, int x0, int y, int lanes, PrimaryPacket& p) {
  p.lanes = lanes;
  for (int i = 0; i < lanes; ++i) {
    const std::size_t pixel = std::size_t(y) * fc.s.width + x0 + i;
    if (needs_random) p.rng[i] = CounterRandom(fc.s.seed, std::uint64_t(fc.frame), pixel);
    pixel_position(fc.frame, x0 + i, y, p.rng[i], p.px[i], p.py[i]);
    p.dirs[i] = fc.rays.plane_direction(p.px[i], p.py[i]);  // t is then in units of |dir|
  }
  for (int i = 0; i < lanes; ++i) {
    p.tnear[i] = 0;
    p.tfar[i] = kInf;
    p.traced[i] =
        fits_embree(fc.rays.origin(), p.dirs[i]) && clip_ray(p.tnear[i], p.tfar[i], fc.rays.origin(), p.dirs[i], fc.clip);
    p.cut[i].reset();
    if (p.traced[i]) p.cut[i] = cut_face(fc.scene, fc.clip, fc.rays.origin(), p.dirs[i], p.tnear[i]);
    if (p.cut[i]) p.traced[i] = false;
  }
}

// Step 2: the traced lanes through Embree, as one packet of 8 (the others masked off) or one by
// one (RenderSettings::packets).
void trace_packet(const FrameContext& fc, RTCIntersectContext& ctx, PrimaryPacket& p) {
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const int lanes = p.lanes;
  if (fc.s.packets) {
    alignas(32) int valid[kPacket];
    alignas(32) RTCRayHit8 rh;
    for (int i = 0; i < kPacket; ++i) {
      valid[i] = i < lanes && p.traced[i] ? -1 : 0;
      const Vec3f& d = p.dirs[i < lanes ? i : 0];
      const Vec3f& o = fc.rays.origin();
      rh.ray.org_x[i] = o.x;
      rh.ray.org_y[i] = o.y;
      rh.ray.org_z[i] = o.z;
      rh.ray.dir_x[i] = d.x;
      rh.ray.dir_y[i] = d.y;
      rh.ray.dir_z[i] = d.z;
      rh.ray.tnear[i] = i < lanes ? p.tnear[i] : 0;
      rh.ray.tfar[i] = i < lanes ? p.tfar[i] : kInf;
      rh.ray.time[i] = 0;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = 0;
      rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect8(valid, fc.scene.handle(), &ctx, &rh);
    for (int i = 0; i < lanes; ++i) {
      p.t[i] = rh.ray.tfar[i];
      p.u[i] = rh.hit.u[i];
      p.ng[i] = {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]};
      p.geom[i] = rh.hit.geomID[i];
      p.prim[i] = rh.hit.primID[i];
    }
  } else {
    for (int i = 0; i < lanes; ++i) {
      RTCRayHit rh = primary_ray(fc.rays, p.px[i], p.py[i]);
      rh.ray.tnear = p.tnear[i];
      rh.ray.tfar = p.tfar[i];
      if (p.traced[i]) rtcIntersect1(fc.scene.handle(), &ctx, &rh);
      p.t[i] = rh.ray.tfar;
      p.u[i] = rh.hit.u;
      p.ng[i] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
      p.geom[i] = rh.hit.geomID;
      p.prim[i] = rh.hit.primID;
    }
  }
}

// Step 3: a lane that starts inside an element at the band hits the cut face there, on the
// plane with the plane's normal.
void take_cut_faces(const FrameContext& fc, PrimaryPacket& p, RayCounts& counts) {
  for (int i = 0; i < p.lanes; ++i) {
    counts.primary += p.traced[i] || p.cut[i] ? 1 : 0;
    if (!p.cut[i]) continue;
    p.t[i] = p.tnear[i];
    p.u[i] = p.cut[i]->u;
    p.ng[i] = Vec3f(fc.clip->normal);
    p.geom[i] = 0;
    p.prim[i] = p.cut[i]->prim;
  }
}

// Step 4: each lane's colour into the framebuffer (and, in the first frame, what it hit).
void shade_packet(const FrameContext& fc, int x0, int y, bool first, PrimaryPacket& p, Framebuffer& fb, RayCounts& counts) {
  for (int i = 0; i < p.lanes; ++i) {
    const std::size_t pixel = std::size_t(y) * fc.s.width + x0 + i;
    Vec3f c = fc.s.background;
    HitSource src{kNoElement, 0};
    if (p.geom[i] != RTC_INVALID_GEOMETRY_ID) {
      src = fc.scene.source(p.prim[i]);
      ++counts.hits;
      c = shade(fc, fc.rays.origin(), p.dirs[i], p.t[i], p.ng[i], src, p.u[i], p.rng[i], counts);
    }
    fb.add(pixel, c);
    if (first) fb.set_hit(pixel, src.element == kNoElement ? kInf : p.t[i] * length(p.dirs[i]), src.element, src.segment);
  }
}

}  // namespace

std::string check_settings(const RenderSettings& s) {
  if (s.width < 1 || s.height < 1 || s.width > kMaxImageSide || s.height > kMaxImageSide)
    return "size " + std::to_string(s.width) + "x" + std::to_string(s.height) + " is outside 1x1 to " +
           std::to_string(kMaxImageSide) + "x" + std::to_string(kMaxImageSide);
  if (s.ao_samples < 0 || s.ao_samples > kMaxAoSamples)
    return "ao samples " + std::to_string(s.ao_samples) + " outside 0 to " + std::to_string(kMaxAoSamples);
  if (!(s.ao_distance >= 0) || !std::isfinite(s.ao_distance)) return "ao distance must be finite and >= 0";
  if (!isfinite(s.light_direction) || !(length(s.light_direction) > 0)) return "light direction must be a finite non-zero vector";
  if (!(s.ambient >= 0 && s.diffuse >= 0) || !std::isfinite(s.ambient) || !std::isfinite(s.diffuse))
    return "light intensities must be finite and >= 0";
  if (!isfinite(s.background)) return "background must be finite";
  if (std::max({std::fabs(s.light_direction.x), std::fabs(s.light_direction.y), std::fabs(s.light_direction.z)}) > 1e30f)
    return "light direction components must lie within ±1e30";
  if (s.clip &&
      (!isfinite(s.clip->point) || !isfinite(s.clip->normal) || std::fabs(length(s.clip->normal) - 1) > 1e-9 ||
       std::max({std::fabs(s.clip->point.x), std::fabs(s.clip->point.y), std::fabs(s.clip->point.z)}) > kMaxCameraCoordinate ||
       std::isnan(s.clip->lo) || std::isnan(s.clip->hi) || !(s.clip->lo <= s.clip->hi)))
    return "clip must have a point within ±1e12 cells, a unit normal and lo <= hi";
  return {};
}

int max_rays_per_pixel(const RenderSettings& s) { return 1 + (s.shadows ? 1 : 0) + s.ao_samples; }

RayCounts render_frame(const RenderScene& scene, const Camera& camera, const RenderSettings& s, Framebuffer& fb,
                       const RenderControl& control) {
  if (fb.width() != s.width || fb.height() != s.height)
    throw std::invalid_argument("framebuffer size does not match the render settings");
  if (const std::string bad = check_settings(s); !bad.empty()) throw std::invalid_argument(bad);
  if (const std::string bad = check_camera(camera); !bad.empty()) throw std::invalid_argument(bad);
  const Box3f b = scene.local_bounds();
  const FrameContext fc{scene,
                        s,
                        CameraRays(camera, s.width, s.height, scene.origin()),
                        ElementPalette(scene, {s.color_by, s.highlight, s.in_focus.get()}),
                        normalize(s.light_direction),
                        s.ao_distance > 0 ? s.ao_distance : 0.1f * length(b.hi - b.lo),
                        fb.frames(),
                        s.clip ? std::optional<PlaneBand>(s.clip->shifted(scene.origin())) : std::nullopt};
  const bool first = fb.frames() == 0;
  const bool needs_random = !first || s.ao_samples > 0;  // jitter, AO directions
  const int tiles_x = (s.width + kTile - 1) / kTile, tiles_y = (s.height + kTile - 1) / kTile;
  const int tiles = tiles_x * tiles_y;
  std::atomic<std::uint64_t> primary{0}, shadow{0}, ao{0}, hits{0};
  std::atomic<bool> stop{false};
  // Parts of whole tiles, each about control.part_rays rays.
  const std::uint64_t tile_rays = std::uint64_t(kTile * kTile) * std::uint64_t(max_rays_per_pixel(s));
  const int part_tiles =
      control.part_rays > 0 ? int(std::clamp<std::uint64_t>(control.part_rays / tile_rays, 1, std::uint64_t(tiles))) : tiles;

  const auto render_tiles = [&](const tbb::blocked_range<int>& range) {
    const FlushDenormals ftz_daz;
    RayCounts counts;
    RTCIntersectContext ctx;
    for (int tile = range.begin(); tile != range.end(); ++tile) {
      if (control.cancelled && (stop.load(std::memory_order_relaxed) || control.cancelled())) {
        stop = true;
        break;
      }
      const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
      const int x1 = std::min(x0 + kTile, s.width), y1 = std::min(y0 + kTile, s.height);
      for (int y = y0; y < y1; ++y) {
        for (int xs = x0; xs < x1; xs += kPacket) {
          PrimaryPacket p;
          aim_packet(fc, needs_random, xs, y, std::min(kPacket, x1 - xs), p);
          trace_packet(fc, ctx, p);
          take_cut_faces(fc, p, counts);
          shade_packet(fc, xs, y, first, p, fb, counts);
        }
      }
    }
    primary += counts.primary;
    shadow += counts.shadow;
    ao += counts.ao;
    hits += counts.hits;
  };
  for (int part = 0; part < tiles && !stop; part += part_tiles) {
    if (part > 0 && control.between_parts) control.between_parts();
    tbb::parallel_for(tbb::blocked_range<int>(part, std::min(part + part_tiles, tiles)), render_tiles);
  }
  if (stop) throw RenderCancelled();
  fb.finish_frame();
  return {primary.load(), shadow.load(), ao.load(), hits.load()};
}

}  // namespace de
