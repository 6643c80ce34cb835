#include "tests/stability/joint_rays.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "core/render/primary_ray.h"
#include "core/render/render_scene.h"

namespace de::stability {

namespace {

constexpr double kPi = std::numbers::pi;

// x turned by angle a about the unit axis k (Rodrigues).
Vec3d turn(const Vec3d& x, const Vec3d& k, double a) {
  return std::cos(a) * x + std::sin(a) * cross(k, x) + ((1 - std::cos(a)) * dot(k, x)) * k;
}

struct Bend {
  Element element;
  double length = 0;
  Vec3d t0, t1, normal;  // tangents and the bisecting plane's normal (t0 + t1, normalised)
  // Per segment: the start frame's first axis, and the ellipse (angle in that frame, radii)
  // at its start and end.
  Vec3d e1[2];
  double angle_end[2] = {0, 0};
  double r_start[2][2], r_end[2][2];
};

Bend make_bend(const JointCase& c, const TubeletSettings& s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  auto between = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  // A random orientation: a random unit axis and angle applied to everything.
  const Vec3d axis = normalize(Vec3d{between(-1, 1), between(-1, 1), between(-1, 1)} + Vec3d{1e-9, 0, 0});
  const double spin = between(0, 2 * kPi);
  auto place = [&](const Vec3d& x) { return turn(x, axis, spin); };
  Bend b;
  b.t0 = place({1, 0, 0});
  b.t1 = place({std::cos(c.bend), std::sin(c.bend), 0});
  b.normal = normalize(b.t0 + b.t1);
  const double r1 = between(0.5, 2), r2 = r1 / c.eccentricity;
  b.length = between(2.5, 6) * r1;
  const double ratio = s.max_radius_ratio * 0.95;
  auto change = [&](double r) { return r * std::exp(between(-1, 1) * std::log(ratio)); };
  const double turn_limit = 0.9 * s.max_rotation;
  const double d1 = between(-turn_limit, turn_limit), d2 = between(-turn_limit, turn_limit);

  // Sample 0: q1 at a random angle ⊥ t0. Sample 1: carried along the bend (about t0 × t1),
  // then turned by d1 about t1. Sample 2: turned by d2 more.
  const Vec3d q0 = turn(place({0, 0, 1}), b.t0, between(0, 2 * kPi));
  const Vec3d binormal = normalize(cross(b.t0, b.t1) + 1e-300 * place({0, 0, 1}));
  const Vec3d carried = c.bend > 0 ? turn(q0, binormal, c.bend) : q0;
  const Vec3d q1 = turn(carried, b.t1, d1);
  const Vec3d q2 = turn(q1, b.t1, d2);
  // Both radii scale together, so a section keeps its shape (a circle stays one: an ellipse
  // that turned into its swapped form would be interpolated another way than the ideal here).
  const double k1 = change(1), k2 = k1 * change(1);
  const double rs[2][2] = {{r1, r2}, {k1 * r1, k1 * r2}};
  const double r_last[2] = {k2 * r1, k2 * r2};
  Element& e = b.element;
  e.id = 1;
  e.phi_min = 0;
  e.phi_max = 1;
  const Vec3d cs[3] = {-b.length * b.t0, {0, 0, 0}, b.length * b.t1};
  const Vec3d qs[3] = {q0, q1, q2};
  const Vec3d ts[3] = {b.t0, b.t1, b.t1};
  for (int k = 0; k < 3; ++k) {
    Sample smp;
    smp.c = cs[k];
    smp.q1 = qs[k];
    smp.q2 = cross(ts[k], qs[k]);
    smp.r1 = k < 2 ? rs[k][0] : r_last[0];
    smp.r2 = k < 2 ? rs[k][1] : r_last[1];
    smp.sigma = 0.5 * k;
    e.samples.push_back(smp);
  }
  // Segment 0 in its frame (e1 = q0): the end ellipse is sample 1's carried back, at angle d1.
  // Segment 1 (e1 = q1): the end ellipse at angle d2.
  b.e1[0] = q0;
  b.e1[1] = q1;
  b.angle_end[0] = d1;
  b.angle_end[1] = d2;
  for (int i = 0; i < 2; ++i) {
    b.r_start[0][i] = rs[0][i];
    b.r_end[0][i] = rs[1][i];
    b.r_start[1][i] = rs[1][i];
    b.r_end[1][i] = r_last[i];
  }
  return b;
}

// A point within 0.9 of the ideal section at arc length `s` from the joint (s < 0: segment 0).
Vec3d target_point(const Bend& b, double s, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const int seg = s < 0 ? 0 : 1;
  const Vec3d t = seg == 0 ? b.t0 : b.t1;
  const double v = seg == 0 ? b.length + s : s;  // from the segment's start
  const double w = v / b.length;
  const Vec3d start = seg == 0 ? -b.length * b.t0 : Vec3d{0, 0, 0};
  const double angle = w * b.angle_end[seg];
  const double ra = (1 - w) * b.r_start[seg][0] + w * b.r_end[seg][0];
  const double rb = (1 - w) * b.r_start[seg][1] + w * b.r_end[seg][1];
  const Vec3d a1 = turn(b.e1[seg], t, angle), a2 = cross(t, a1);
  const double rho = 0.9 * std::sqrt(u(rng)), psi = 2 * kPi * u(rng);
  return start + v * t + (rho * std::cos(psi) * ra) * a1 + (rho * std::sin(psi) * rb) * a2;
}

// A point in the plane bisecting the bend, inside the tube in both joined modes: within 0.9 of
// the smallest semi-axis of the three samples' sections from the joint's centre. Every section
// of either tubelet holds that disc (an interpolated section holds what both its ends hold),
// and so does a round joint's spheroid, which holds sample 1's section turned into the plane.
Vec3d plane_target(const Bend& b, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  double smallest = HUGE_VAL;
  for (int seg = 0; seg < 2; ++seg)
    for (int i = 0; i < 2; ++i) smallest = std::min({smallest, b.r_start[seg][i], b.r_end[seg][i]});
  const Vec3d a1 = any_perpendicular(b.normal), a2 = cross(b.normal, a1);
  const double rho = 0.9 * smallest * std::sqrt(u(rng)), psi = 2 * kPi * u(rng);
  return rho * std::cos(psi) * a1 + rho * std::sin(psi) * a2;
}

// A unit direction lying in the plane with unit normal n.
Vec3d in_plane_direction(const Vec3d& n, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  for (;;) {
    const Vec3d r{g(rng), g(rng), g(rng)};
    const Vec3d d = r - dot(r, n) * n;
    if (length(d) > 1e-3) return normalize(d);
  }
}

}  // namespace

const char* joint_aim_name(JointAim a) {
  switch (a) {
    case JointAim::random: return "random";
    case JointAim::in_plane: return "in_plane";
    case JointAim::near_plane: return "near_plane";
    case JointAim::binormal: return "binormal";
  }
  return "random";
}

JointCounts measure_joint(const JointCase& c, const TubeletSettings& settings, int elements, int rays_per_element,
                          std::uint64_t seed, JointAim aim) {
  static EmbreeDevice device;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  JointCounts out;
  for (int n = 0; n < elements; ++n) {
    const Bend b = make_bend(c, settings, rng);
    const RenderScene scene(device, {&b.element}, settings);
    for (const Tubelet& tb : scene.tubelets()) out.round_joints += tb.joint.present();
    const double reach = std::max(b.r_start[0][0], b.r_start[0][1]);
    const double far = 10 * (b.length + reach);
    for (int r = 0; r < rays_per_element; ++r) {
      Vec3d p, d;
      if (aim == JointAim::random) {
        // A target on its own segment's side of the bisecting plane.
        for (;;) {
          const double s = reach * (2 * u(rng) - 1);
          p = target_point(b, s, rng);
          if ((dot(p, b.normal) < 0) == (s < 0)) break;
        }
        d = normalize(Vec3d{g(rng), g(rng), g(rng)});
      } else {
        p = plane_target(b, rng);
        const Vec3d binormal = cross(b.t0, b.t1);
        if (aim == JointAim::binormal && length(binormal) > 1e-12) {
          d = (u(rng) < 0.5 ? 1.0 : -1.0) * normalize(binormal);
        } else {
          d = in_plane_direction(b.normal, rng);
          if (aim == JointAim::near_plane) {
            const double tilt = std::pow(10.0, -7 + 5 * u(rng)) * (u(rng) < 0.5 ? 1 : -1);
            d = normalize(d + tilt * b.normal);
          }
        }
      }
      const Vec3f org(p - far * d - scene.origin()), dir(d);
      RTCRayHit rh;
      rh.ray = embree_ray(org, dir, std::numeric_limits<float>::infinity());
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      rtcIntersect1(scene.handle(), &ctx, &rh);
      ++out.rays;
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || double(rh.ray.tfar) > far * (1 + 1e-6)) {
        ++out.see_through;
      } else if (rh.hit.Ng_x * dir.x + rh.hit.Ng_y * dir.y + rh.hit.Ng_z * dir.z > 0) {
        ++out.back_face;
      }
    }
  }
  return out;
}

}  // namespace de::stability
