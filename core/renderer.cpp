#include "core/renderer.h"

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

// Counter-based random numbers: a pixel's stream depends on (seed, frame, pixel) only, so
// images do not depend on how tiles are scheduled.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class PixelRandom {
 public:
  PixelRandom() = default;
  PixelRandom(std::uint64_t seed, int frame, std::uint64_t pixel)
      : state_(splitmix64(seed ^ splitmix64(std::uint64_t(frame) ^ splitmix64(pixel)))) {}
  float next() {  // uniform in [0, 1)
    state_ = splitmix64(state_);
    return float(state_ >> 40) * (1.0f / 16777216.0f);
  }

 private:
  std::uint64_t state_ = 0;
};

// A cosine-weighted direction in the hemisphere around unit n (Malley's method).
Vec3f cosine_hemisphere(const Vec3f& n, float u1, float u2) {
  const float r = std::sqrt(u1), phi = 2 * std::numbers::pi_v<float> * u2;
  const Vec3f t = any_perpendicular(n), b = cross(n, t);
  return r * std::cos(phi) * t + r * std::sin(phi) * b + std::sqrt(std::max(0.0f, 1 - u1)) * n;
}

Vec3f hsv(float h, float s, float v) {
  const float h6 = 6 * (h - std::floor(h));
  const int i = int(h6);
  const float f = h6 - float(i), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i % 6) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

// A perceptually ordered map (viridis, five stops, linear RGB).
Vec3f colour_map(float x) {
  static const std::array<Vec3f, 5> stops = {
      Vec3f{0.072f, 0.004f, 0.125f}, Vec3f{0.036f, 0.104f, 0.319f}, Vec3f{0.018f, 0.330f, 0.295f},
      Vec3f{0.211f, 0.638f, 0.102f}, Vec3f{0.888f, 0.807f, 0.015f}};
  x = std::clamp(x, 0.0f, 1.0f) * float(stops.size() - 1);
  const int i = std::min(int(x), int(stops.size()) - 2);
  const float f = x - float(i);
  return (1 - f) * stops[i] + f * stops[i + 1];
}

// sRGB encoding through a table: 4096 steps of linear input are finer than 8-bit output needs.
unsigned char to_srgb8(float linear) {
  static const std::array<unsigned char, 4097> table = [] {
    std::array<unsigned char, 4097> t{};
    for (int i = 0; i <= 4096; ++i) {
      const double c = i / 4096.0;
      const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
      t[i] = (unsigned char)std::lround(255 * s);
    }
    return t;
  }();
  return table[std::size_t(std::clamp(linear, 0.0f, 1.0f) * 4096.0f + 0.5f)];
}

struct FrameContext {
  const RenderScene& scene;
  const RenderSettings& s;
  CameraRays rays;
  std::vector<Vec3f> colours;
  Vec3f light;
  float ao_distance;
  int frame;
};

struct TileCounts {
  std::uint64_t primary = 0, shadow = 0, ao = 0;
};

RTCRay secondary_ray(const Vec3f& o, const Vec3f& d, float tfar) {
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

bool occluded(const FrameContext& fc, const Vec3f& o, const Vec3f& d, float tfar) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r = secondary_ray(o, d, tfar);
  rtcOccluded1(fc.scene.handle(), &ctx, &r);
  return r.tfar < 0;
}

// Shades one primary hit (scivis: albedo × (ambient × AO visibility + diffuse × N·L × shadow)).
Vec3f shade(const FrameContext& fc, const Vec3f& org, const Vec3f& dir, float t, const Vec3f& ng, std::uint32_t element,
            PixelRandom& rng, TileCounts& counts) {
  Vec3f n = normalize(ng);
  if (dot(n, dir) > 0) n = -n;  // seen from inside (through an open end): light the side we see
  const Vec3f p = org + t * dir + fc.scene.ray_epsilon() * n;
  float ambient = fc.s.ambient;
  if (fc.s.ao_samples > 0) {
    int open = 0;
    for (int i = 0; i < fc.s.ao_samples; ++i) {
      const float u1 = rng.next(), u2 = rng.next();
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
  return (ambient + direct) * fc.colours[element];
}

void init_primary(RTCRayHit& rh, const Vec3f& o, const Vec3f& d) {
  rh.ray = secondary_ray(o, d, kInf);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

// The sample position of pixel (x, y) in this frame: the centre first, then jittered.
void pixel_position(int frame, int x, int y, PixelRandom& rng, float& px, float& py) {
  const float jx = frame == 0 ? 0.5f : rng.next(), jy = frame == 0 ? 0.5f : rng.next();
  px = float(x) + jx;
  py = float(y) + jy;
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
  return {};
}

Framebuffer::Framebuffer(int width, int height)
    : width_(width), height_(height), accum_(std::size_t(width) * height * 3, 0.0f),
      depth_(std::size_t(width) * height, kInf), element_(std::size_t(width) * height, kNoElement),
      segment_(std::size_t(width) * height, 0) {}

std::vector<float> Framebuffer::rgb() const {
  std::vector<float> out(accum_.size());
  const float scale = frames_ > 0 ? 1.0f / float(frames_) : 0.0f;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::clamp(accum_[i] * scale, 0.0f, 1.0f);
  return out;
}

std::vector<unsigned char> Framebuffer::rgb8() const {
  std::vector<unsigned char> out(accum_.size());
  const float scale = frames_ > 0 ? 1.0f / float(frames_) : 0.0f;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = to_srgb8(accum_[i] * scale);
  return out;
}

std::vector<Vec3f> element_colors(const RenderScene& scene, ColorBy by) {
  const auto& el = scene.elements();
  std::vector<Vec3f> out(el.size());
  if (by == ColorBy::id) {
    for (std::size_t i = 0; i < el.size(); ++i) {
      const std::uint64_t h = splitmix64(el[i].id);
      const Vec3f c = hsv(float(h >> 40) / 16777216.0f, 0.55f, 0.92f);
      out[i] = {std::pow(c.x, 2.2f), std::pow(c.y, 2.2f), std::pow(c.z, 2.2f)};  // to linear
    }
    return out;
  }
  auto value = [&](const SceneElement& e) { return by == ColorBy::length ? e.linear_length : e.scalar_difference; };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const SceneElement& e : el) {
    lo = std::min(lo, value(e));
    hi = std::max(hi, value(e));
  }
  for (std::size_t i = 0; i < el.size(); ++i)
    out[i] = colour_map(hi > lo ? float((value(el[i]) - lo) / (hi - lo)) : 0.5f);
  return out;
}

RayCounts render_frame(const RenderScene& scene, const Camera& camera, const RenderSettings& s, Framebuffer& fb) {
  if (fb.width() != s.width || fb.height() != s.height)
    throw std::invalid_argument("framebuffer size does not match the render settings");
  if (const std::string bad = check_settings(s); !bad.empty()) throw std::invalid_argument(bad);
  if (const std::string bad = check_camera(camera); !bad.empty()) throw std::invalid_argument(bad);
  const Box3f b = scene.bounds();
  const FrameContext fc{scene,
                        s,
                        CameraRays(camera, s.width, s.height),
                        element_colors(scene, s.color_by),
                        normalize(s.light_direction),
                        s.ao_distance > 0 ? s.ao_distance : 0.1f * length(b.hi - b.lo),
                        fb.frames()};
  const bool first = fb.frames() == 0;
  const bool needs_random = !first || s.ao_samples > 0;  // jitter, AO directions
  const int tiles_x = (s.width + kTile - 1) / kTile, tiles_y = (s.height + kTile - 1) / kTile;
  std::atomic<std::uint64_t> primary{0}, shadow{0}, ao{0};

  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const tbb::blocked_range<int>& range) {
    TileCounts counts;
    RTCIntersectContext ctx;
    for (int tile = range.begin(); tile != range.end(); ++tile) {
      const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
      const int x1 = std::min(x0 + kTile, s.width), y1 = std::min(y0 + kTile, s.height);
      for (int y = y0; y < y1; ++y) {
        for (int xs = x0; xs < x1; xs += kPacket) {
          const int lanes = std::min(kPacket, x1 - xs);
          PixelRandom rng[kPacket];
          Vec3f dirs[kPacket];
          for (int i = 0; i < lanes; ++i) {
            const std::size_t pixel = std::size_t(y) * s.width + xs + i;
            if (needs_random) rng[i] = PixelRandom(s.seed, fc.frame, pixel);
            float px, py;
            pixel_position(fc.frame, xs + i, y, rng[i], px, py);
            dirs[i] = fc.rays.plane_direction(px, py);  // t is then in units of |dir|
          }
          // Primary rays: one packet of up to 8 (invalid lanes masked off), or one by one.
          float t[kPacket];
          Vec3f ng[kPacket];
          unsigned geom[kPacket], prim[kPacket];
          rtcInitIntersectContext(&ctx);
          ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
          if (s.packets) {
            alignas(32) int valid[kPacket];
            alignas(32) RTCRayHit8 rh;
            for (int i = 0; i < kPacket; ++i) {
              valid[i] = i < lanes ? -1 : 0;
              const Vec3f& d = dirs[i < lanes ? i : 0];
              const Vec3f& o = fc.rays.origin();
              rh.ray.org_x[i] = o.x; rh.ray.org_y[i] = o.y; rh.ray.org_z[i] = o.z;
              rh.ray.dir_x[i] = d.x; rh.ray.dir_y[i] = d.y; rh.ray.dir_z[i] = d.z;
              rh.ray.tnear[i] = 0; rh.ray.tfar[i] = kInf; rh.ray.time[i] = 0;
              rh.ray.mask[i] = 0xFFFFFFFFu; rh.ray.id[i] = 0; rh.ray.flags[i] = 0;
              rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
              rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect8(valid, scene.handle(), &ctx, &rh);
            for (int i = 0; i < lanes; ++i) {
              t[i] = rh.ray.tfar[i];
              ng[i] = {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]};
              geom[i] = rh.hit.geomID[i];
              prim[i] = rh.hit.primID[i];
            }
          } else {
            for (int i = 0; i < lanes; ++i) {
              RTCRayHit rh;
              init_primary(rh, fc.rays.origin(), dirs[i]);
              rtcIntersect1(scene.handle(), &ctx, &rh);
              t[i] = rh.ray.tfar;
              ng[i] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
              geom[i] = rh.hit.geomID;
              prim[i] = rh.hit.primID;
            }
          }
          counts.primary += std::uint64_t(lanes);
          for (int i = 0; i < lanes; ++i) {
            const std::size_t pixel = std::size_t(y) * s.width + xs + i;
            Vec3f c = s.background;
            HitSource src{kNoElement, 0};
            if (geom[i] != RTC_INVALID_GEOMETRY_ID) {
              src = scene.source(prim[i]);
              c = shade(fc, fc.rays.origin(), dirs[i], t[i], ng[i], src.element, rng[i], counts);
            }
            fb.accum_[3 * pixel + 0] = (first ? 0 : fb.accum_[3 * pixel + 0]) + c.x;
            fb.accum_[3 * pixel + 1] = (first ? 0 : fb.accum_[3 * pixel + 1]) + c.y;
            fb.accum_[3 * pixel + 2] = (first ? 0 : fb.accum_[3 * pixel + 2]) + c.z;
            if (first) {
              fb.depth_[pixel] = src.element == kNoElement ? kInf : t[i] * length(dirs[i]);
              fb.element_[pixel] = src.element;
              fb.segment_[pixel] = src.segment;
            }
          }
        }
      }
    }
    primary += counts.primary;
    shadow += counts.shadow;
    ao += counts.ao;
  });
  ++fb.frames_;
  return {primary.load(), shadow.load(), ao.load()};
}

}  // namespace de
