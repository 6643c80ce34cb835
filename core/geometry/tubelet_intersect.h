// Ray–tubelet intersection (paper §4.1–4.3 and appendix, derived anew;
// ARCHITECTURE.md, "Tubelets").
//
// In the tubelet's frame (tubelet.h) a ray o + t·d has
//   in-plane offset  w(t) = h + t·g,   h = ((o−c0)·u1, (o−c0)·u2),  g = (d·u1, d·u2),
//   axis position    v(t) = f + t·e,   f = (o−c0)·t,                e = d·t.
// The paper's g and h are these vectors in 3D (d − e·t and o − c_σ − f·t); in the frame their
// t-component vanishes. The hull F(t) = w(t)ᵀ M(v(t)) w(t) = 1 with M(v) = m0 + v·dm is
//   (t·g + h)ᵀ (t·B + C) (t·g + h) = 1,   B = e·dm,   C = m0 + f·dm,
// i.e. a3 t³ + a2 t² + a1 t + a0 = 0 with
//   a3 = gᵀBg,   a2 = 2 gᵀBh + gᵀCg,   a1 = hᵀBh + 2 gᵀCh,   a0 = hᵀCh − 1.
// (The appendix defines 2D := (A1 − A0)/L but then uses A0 + f·D + t·e·D: the factor 2 is a
// slip; here dm = (m1 − m0)/L enters once.) Degrees drop by themselves: a constant section
// (dm = 0) or a ray ⊥ the axis (e = 0) gives B = 0, a quadratic; a ray along the axis (g = 0)
// leaves only a1 t + a0, a linear equation.
//
// The tubelet's clip region (slab and joint planes, tubelet.h) bounds t linearly; beyond
// v ∈ [0, L] (at a mitred joint) the section is constant, so F there is a quadratic of the same
// form with dm = 0. A closed face is hit where the ray crosses it inside the section. A round
// joint's spheroid is a quadric of its own.
//
// Robustness, step by step:
// 0. Most calls are for rays through the box of a neighbour of the tubelet they hit (boxes of
//    consecutive tubelets overlap): a float test rejects the rays that miss the slab within the
//    bounding cylinder, with a margin far wider than its own rounding, before the double set-up.
// 1. Clip t to the clip region, to the bounding cylinder |w| ≤ radius_bound and to the
//    elliptic cylinders of the two end sections. Roots are accepted only there, and the interval
//    is finite, which step 2 needs.
// 2. Split that interval where v crosses 0 and L. Within [0, L] re-centre the ray at the middle
//    of its part before forming the coefficients, so that |h| ≤ radius_bound: a camera 10³ cells
//    away no longer costs hᵀCh − 1 its digits. Beyond it the wall is an end section's elliptic
//    cylinder, whose crossings step 1c has already found.
// 3. Solve in Real (double by default; float is kept for comparison in the benchmark). Two
//    solvers (cubic_solver.h): Blinn's closed form as in the paper, each root polished by one
//    Newton step, or the first root bracketed in the interval. Both meet the same accuracy in
//    de-bench-stability; the bracketed one is the default because it is about 1.6× faster
//    (it needs no trigonometry and stops at the first root).
// 4. The normal is the exact gradient of F(p) = (p − c(v))ᵀ A(v) (p − c(v)) with v = (p−c0)·t:
//    in the frame ∇F = (2·M(v)·w, wᵀ·dm·w).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/geometry/cubic_solver.h"
#include "core/geometry/tubelet.h"

namespace de {

enum class CubicMethod { blinn, bracketed };
inline constexpr CubicMethod kDefaultCubicMethod = CubicMethod::bracketed;

struct TubeletHit {
  float t = 0;
  Vec3f normal;  // outward geometric normal in world space, not normalised
  float v = 0;   // where along the axis (tubelet frame)
  bool cap = false;
};

namespace tubelet_detail {

// The first root in [slo, shi] of (s·g + H)ᵀ (s·B + C) (s·g + H) = 1 (ray re-centred, step 2).
template <class Real, CubicMethod Method>
bool first_wall_root(Real gx, Real gy, Real Hx, Real Hy, const Sym2<Real>& Cm, const Sym2<Real>& Bm, Real slo, Real shi, Real t0,
                     Real& root) {
  const Real a3 = Bm.quad(gx, gy);
  const Real a2 = Real(2) * Bm.bilinear(gx, gy, Hx, Hy) + Cm.quad(gx, gy);
  const Real a1 = Bm.quad(Hx, Hy) + Real(2) * Cm.bilinear(gx, gy, Hx, Hy);
  const Real a0 = Cm.quad(Hx, Hy) - Real(1);
  if constexpr (Method == CubicMethod::blinn) {
    Real roots[3];
    const int n = solve_cubic_blinn(a3, a2, a1, a0, roots);
    Real best = std::numeric_limits<Real>::infinity();
    for (int i = 0; i < n; ++i) {
      const Real s = polish_cubic_root(a3, a2, a1, a0, roots[i]);
      if (s >= slo && s <= shi && s < best) best = s;
    }
    root = best;
    return best < std::numeric_limits<Real>::infinity();
  } else {
    // t is returned as float: a tolerance of 1e-9 of t (and 1e-12 of the interval) is far below
    // its rounding.
    const Real tol = Real(1e-9) * (std::fabs(t0) + (shi - slo)) + Real(1e-12) * (shi - slo);
    return first_root_bracketed(a3, a2, a1, a0, slo, shi, tol, root);
  }
}

// The nearer crossing with the round joint's spheroid (centre v = L on the axis) in (tnear, tfar).
template <class Real>
bool spheroid_hit(const Tubelet& tb, Real hx, Real hy, Real f, Real gx, Real gy, Real e, Real tnear, Real tfar, Real& t_hit,
                  Real n[3]) {
  const Real bx = tb.joint.axis_x, by = tb.joint.axis_y;
  const Real ic2 = Real(1) / (Real(tb.joint.c) * tb.joint.c);
  const Real kappa = Real(1) / (Real(tb.joint.a) * tb.joint.a) - ic2;
  const Real hz = f - Real(tb.length);
  // Q(X) = |X|²/c² + κ·(X·b)², X = H + t·G; re-centred at the closest approach to the centre.
  const Real gg = gx * gx + gy * gy + e * e;
  if (!(gg > 0)) return false;
  const Real tc = -(hx * gx + hy * gy + hz * e) / gg;
  const Real Hx = hx + tc * gx, Hy = hy + tc * gy, Hz = hz + tc * e;
  // Most rays pass outside the spheroid's bounding sphere (radius max(a, c)).
  const Real rs = std::max(Real(tb.joint.a), Real(tb.joint.c)) * Real(1 + 1e-6);
  if (Hx * Hx + Hy * Hy + Hz * Hz > rs * rs) return false;
  const Real gb = gx * bx + gy * by, Hb = Hx * bx + Hy * by;
  const Real A = gg * ic2 + kappa * gb * gb;
  const Real B = (gx * Hx + gy * Hy + e * Hz) * ic2 + kappa * gb * Hb;
  const Real C = (Hx * Hx + Hy * Hy + Hz * Hz) * ic2 + kappa * Hb * Hb - Real(1);
  Real roots[2];
  if (!(A > 0) || solve_half_quadratic(A, B, C, roots) == 0) return false;
  Real s = roots[0];
  if (!(tc + s > tnear)) s = roots[1];
  if (!(tc + s > tnear && tc + s < tfar)) return false;
  t_hit = tc + s;
  const Real Xx = Hx + s * gx, Xy = Hy + s * gy, Xz = Hz + s * e, Xb = Xx * bx + Xy * by;
  n[0] = Xx * ic2 + kappa * Xb * bx;
  n[1] = Xy * ic2 + kappa * Xb * by;
  n[2] = Xz * ic2;
  return true;
}

// Step 0: true only if the ray surely misses the part of the slab that lies
// within the bounding cylinder, in (tnear, tfar). Computed in float with a margin of 10⁻⁵ of
// the magnitudes involved (about 170 float ulps): it never rejects a ray the double kernel
// would hit (tests/unit: TubeletIntersect.FloatRejectNeverDropsAHit). Rays nearly along the
// axis are left to the rest, and so are rays that pass a round joint's bounding sphere.
inline bool surely_missed(const Tubelet& tb, const Vec3f& org, const Vec3f& dir, float tnear, float tfar) {
  const Vec3f ro = org - tb.c0;
  const float hx = dot(ro, tb.u1), hy = dot(ro, tb.u2), f = dot(ro, tb.t);
  const float gx = dot(dir, tb.u1), gy = dot(dir, tb.u2), e = dot(dir, tb.t);
  const float gg = gx * gx + gy * gy, dd = gg + e * e;
  auto big = [](const Vec3f& v) { return std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z); };
  const float m = 1e-5f * (big(org) + big(tb.c0) + big(ro) + tb.length + std::fabs(tb.vmin) + std::fabs(tb.vmax) +
                           tb.radius_bound + tb.joint.a + tb.joint.c);
  if (tb.joint.present()) {
    // A round joint's spheroid (centre v = L on the axis) lies in a sphere of radius max(a, c):
    // a ray that passes it may still hit the slab part below.
    const float hz = f - tb.length, tj = -(hx * gx + hy * gy + hz * e) / dd;
    const float qx = hx + tj * gx, qy = hy + tj * gy, qz = hz + tj * e, rs = std::max(tb.joint.a, tb.joint.c) + m;
    if (!(qx * qx + qy * qy + qz * qz > rs * rs)) return false;
  }
  if (!(gg > 1e-4f * dd)) return false;
  const float R = tb.radius_bound + m;
  const float tc = -(hx * gx + hy * gy) / gg;
  const float px = hx + tc * gx, py = hy + tc * gy;
  const float miss2 = R * R - (px * px + py * py);
  if (miss2 < 0) return true;
  const float half = std::sqrt(miss2 / gg), pad = m / std::sqrt(dd);
  const float t0 = std::max(tc - half - pad, tnear - pad), t1 = std::min(tc + half + pad, tfar + pad);
  if (!(t0 <= t1)) return true;
  const float vlo = tb.vmin, vhi = tb.vmax;
  const float va = f + t0 * e, vb = f + t1 * e;
  return std::max(va, vb) < vlo - m || std::min(va, vb) > vhi + m;
}

// The ray in the tubelet's frame (the header's h, f, g, e), in Real.
template <class Real>
struct FrameRay {
  Real hx, hy, f;  // origin − c0 across and along the axis
  Real gx, gy, e;  // direction across and along the axis
};

template <class Real>
FrameRay<Real> frame_ray(const Tubelet& tb, const Vec3f& org, const Vec3f& dir) {
  using V = Vec3<Real>;
  const V ro = V(org) - V(tb.c0);
  const V rd(dir), u1(tb.u1), u2(tb.u2), ax(tb.t);
  return {dot(ro, u1), dot(ro, u2), dot(ro, ax), dot(rd, u1), dot(rd, u2), dot(rd, ax)};
}

// The nearest hit so far: t, the normal in the frame (across, across, along), v, on a face.
template <class Real>
struct FrameHit {
  Real t = std::numeric_limits<Real>::infinity();
  Real n[3] = {0, 0, 0};
  Real v = 0;
  bool cap = false;
};

// The section matrix along the axis: interpolated in [0, L], the end sections held beyond.
template <class Real>
struct Sections {
  explicit Sections(const Tubelet& tb)
      : m0(sym2_cast<Real>(tb.m0)), m1(sym2_cast<Real>(tb.m1)), dm(tb.template slope<Real>()), L(tb.length) {}
  Sym2<Real> at(Real v) const { return v <= 0 ? m0 : (v >= L ? m1 : m0 + v * dm); }
  Sym2<Real> m0, m1, dm;
  Real L;
};

// Most calls are misses: a ray that passes the axis farther than the radius bound misses the
// walls and faces (which lie within it), though not a round joint's spheroid.
template <class Real>
bool beyond_radius_bound(const Tubelet& tb, const FrameRay<Real>& r) {
  const Real R = tb.radius_bound, gg = r.gx * r.gx + r.gy * r.gy;
  const Real hg = r.hx * r.gx + r.hy * r.gy, hh = r.hx * r.hx + r.hy * r.hy;
  // Squared closest distance to the axis: |h|² − (h·g)²/|g|² (or |h|² for rays along it).
  return gg > 0 ? (hh * gg - hg * hg > R * R * gg) : (hh > R * R);
}

// Step 1a: the ray's interval within the clip region, four half-spaces α + t·β ≥ 0: the slab's
// two faces and the two joint planes (tested only when tilted; a flat one is the slab's face).
// Faces 0 and 1 close the start, 2 and 3 the end.
template <class Real>
struct ClipRegion {
  Real lo, hi;
  int lo_face = -1, hi_face = -1;  // the face the ray enters and leaves by (−1: none)
  bool empty = false;              // a ray parallel to a face and outside it
  bool holds_ray() const { return !empty && lo <= hi; }
};

template <class Real>
inline ClipRegion<Real> clip_region(const Tubelet& tb, const FrameRay<Real>& r, Real tnear, Real tfar) {
  ClipRegion<Real> c{tnear, tfar, -1, -1, false};
  auto clip = [&c](Real alpha, Real beta, int face) {
    if (beta > 0) {
      const Real t = -alpha / beta;
      if (t > c.lo) {
        c.lo = t;
        c.lo_face = face;
      }
    } else if (beta < 0) {
      const Real t = -alpha / beta;
      if (t < c.hi) {
        c.hi = t;
        c.hi_face = face;
      }
    } else if (alpha < 0) {
      c.empty = true;
    }
  };
  const Real ks[2] = {tb.start.tilt_x, tb.start.tilt_y}, ke[2] = {tb.end.tilt_x, tb.end.tilt_y};
  clip(r.f - Real(tb.vmin), r.e, 0);
  if (ks[0] != 0 || ks[1] != 0)
    clip(r.f - Real(tb.start.offset) - ks[0] * r.hx - ks[1] * r.hy, r.e - ks[0] * r.gx - ks[1] * r.gy, 1);
  clip(Real(tb.vmax) - r.f, -r.e, 2);
  if (ke[0] != 0 || ke[1] != 0)
    clip(Real(tb.end.offset) + ke[0] * r.hx + ke[1] * r.hy - r.f, ke[0] * r.gx + ke[1] * r.gy - r.e, 3);
  return c;
}

// Steps 1b and 1c: where a wall root may lie: the clip region within the bounding cylinder
// |h + t·g| ≤ R and within the elliptic cylinders of the two end sections, whose union holds
// every section (tubelet.h): tighter than the circle for eccentric sections.
template <class Real>
struct WallWindow {
  bool open = false;
  Real lo = 0, hi = 0;
  Real tc = 0;  // where the ray comes closest to the axis
  // The crossings of the end sections' elliptic cylinders, relative to tc: beyond [0, L] they
  // are the wall itself.
  Real cyl[2][2] = {{std::numeric_limits<Real>::infinity(), -std::numeric_limits<Real>::infinity()},
                    {std::numeric_limits<Real>::infinity(), -std::numeric_limits<Real>::infinity()}};
};

template <class Real>
inline WallWindow<Real> wall_window(const Tubelet& tb, const FrameRay<Real>& r, const ClipRegion<Real>& clip,
                                    const Sections<Real>& sections, Real nearest) {
  constexpr Real kInf = std::numeric_limits<Real>::infinity();
  WallWindow<Real> w;
  if (!clip.holds_ray()) return w;
  const Real R = tb.radius_bound, gg = r.gx * r.gx + r.gy * r.gy;
  Real lo = clip.lo, hi = clip.hi;
  if (gg > 0) {
    const Real inv_gg = Real(1) / gg;
    w.tc = -(r.hx * r.gx + r.hy * r.gy) * inv_gg;
    const Real px = r.hx + w.tc * r.gx, py = r.hy + w.tc * r.gy;  // closest approach to the axis
    const Real miss2 = R * R - (px * px + py * py);
    const Real half = miss2 < 0 ? Real(0) : std::sqrt(miss2 * inv_gg);
    lo = std::max(lo, w.tc - half);
    hi = std::min(hi, w.tc + half);
    // Most rays that reach this far pass a neighbour of the tubelet they hit: through its
    // cylinder but outside its slab. They end here, before the end sections' quadratics.
    if (miss2 < 0 || lo > hi) return w;
    // Step 1c, solved about tc, where the offset from the axis is at most R, so the quadratics
    // are well conditioned.
    const Real v_ends[2] = {std::clamp(Real(tb.vmin), Real(0), sections.L), std::clamp(Real(tb.vmax), Real(0), sections.L)};
    Real elo = kInf, ehi = -kInf;
    for (int end = 0; end < 2; ++end) {
      const Sym2<Real> M = sections.at(v_ends[end]);
      Real roots[2];
      if (solve_half_quadratic(M.quad(r.gx, r.gy), M.bilinear(r.gx, r.gy, px, py), M.quad(px, py) - Real(1), roots) == 0)
        continue;
      w.cyl[end][0] = roots[0];
      w.cyl[end][1] = roots[1];
      elo = std::min(elo, roots[0]);
      ehi = std::max(ehi, roots[1]);
    }
    if (!(elo <= ehi)) return w;
    const Real pad = Real(1e-9) * (ehi - elo) + Real(4) * std::numeric_limits<Real>::epsilon() * std::fabs(w.tc);
    lo = std::max(lo, w.tc + elo - pad);
    hi = std::min(hi, w.tc + ehi + pad);
  } else if (r.hx * r.hx + r.hy * r.hy > R * R) {
    return w;
  }
  w.open = lo <= hi && lo < nearest;
  w.lo = lo;
  w.hi = hi;
  return w;
}

// Steps 2 and 3: the nearest root of the wall in the window, part by part in the order the ray
// meets them (v < 0 and v > L only at mitred ends, with the end sections held constant).
// Inlined by force: called out of line, it cost 2.4% more instructions in de-render --bench.
template <class Real, CubicMethod Method>
[[gnu::always_inline]] inline void nearest_wall_hit(const Tubelet& tb, const FrameRay<Real>& r, const Sections<Real>& sections,
                                                    const WallWindow<Real>& w, FrameHit<Real>& best) {
  const Real L = sections.L, gg = r.gx * r.gx + r.gy * r.gy;
  Real cuts[4] = {w.lo, w.hi, w.hi, w.hi};
  int n = 1;
  if (r.e != 0 && (tb.vmin < 0 || tb.vmax > L)) {  // only a mitred end reaches beyond [0, L]
    const Real inv_e = Real(1) / r.e;
    for (const Real vk : {Real(0), L}) {
      const Real tk = (vk - r.f) * inv_e;
      if (tk > w.lo && tk < w.hi) cuts[n++] = tk;
    }
    if (n == 3 && cuts[2] < cuts[1]) std::swap(cuts[1], cuts[2]);
  }
  cuts[n] = w.hi;
  const Sym2<Real> zero{0, 0, 0};
  for (int i = 0; i < n && cuts[i] < best.t; ++i) {
    const Real a = cuts[i], b = std::min(cuts[i + 1], best.t);
    if (!(b >= a)) continue;
    const Real t0 = Real(0.5) * (a + b);
    const Real Hx = r.hx + t0 * r.gx, Hy = r.hy + t0 * r.gy, F0 = r.f + t0 * r.e;
    const bool interpolated = F0 > 0 && F0 < L;
    const Sym2<Real> slope = interpolated ? sections.dm : zero;
    const Sym2<Real> Cm = sections.at(F0);
    Real s;
    if (interpolated || gg == 0) {
      if (!first_wall_root<Real, Method>(r.gx, r.gy, Hx, Hy, Cm, r.e * slope, a - t0, b - t0, t0, s)) continue;
    } else {
      // Beyond [0, L] the wall is the end section's elliptic cylinder, already crossed in step
      // 1c: its first crossing in [a, b].
      const Real* c = w.cyl[F0 <= 0 ? 0 : 1];
      const Real c0 = w.tc + c[0], c1 = w.tc + c[1];
      if (c0 >= a && c0 <= b) s = c0 - t0;
      else if (c1 >= a && c1 <= b) s = c1 - t0;
      else continue;
    }
    best.t = t0 + s;
    const Real wx = Hx + s * r.gx, wy = Hy + s * r.gy;
    best.v = F0 + s * r.e;
    const Sym2<Real> M = Cm + (s * r.e) * slope;
    best.n[0] = Real(2) * (M.a * wx + M.b * wy);
    best.n[1] = Real(2) * (M.b * wx + M.c * wy);
    best.n[2] = slope.quad(wx, wy);
    best.cap = false;
    return;
  }
}

// Closed faces: hit where the ray enters or leaves the clip region inside the section.
template <class Real>
inline void nearest_face_hit(const Tubelet& tb, const FrameRay<Real>& r, const ClipRegion<Real>& clip,
                             const Sections<Real>& sections, Real tnear, Real tfar, FrameHit<Real>& best) {
  if (tb.caps == 0 || !clip.holds_ray()) return;
  for (const auto& [t_face, face] : {std::pair{clip.lo, clip.lo_face}, std::pair{clip.hi, clip.hi_face}}) {
    if (face < 0 || !(t_face > tnear && t_face < tfar && t_face < best.t)) continue;
    if (!(tb.caps & (face < 2 ? Tubelet::kCapAtMin : Tubelet::kCapAtMax))) continue;
    const Real wx = r.hx + t_face * r.gx, wy = r.hy + t_face * r.gy, vc = r.f + t_face * r.e;
    if (sections.at(vc).quad(wx, wy) > Real(1)) continue;
    best.t = t_face;
    best.v = vc;
    best.cap = true;
    // The face's outward normal in the frame: the slab's ±axis, a joint plane's tilted one.
    const Real n[4][2] = {{0, 0}, {tb.start.tilt_x, tb.start.tilt_y}, {0, 0}, {-Real(tb.end.tilt_x), -Real(tb.end.tilt_y)}};
    best.n[0] = n[face][0];
    best.n[1] = n[face][1];
    best.n[2] = face < 2 ? Real(-1) : Real(1);
  }
}

}  // namespace tubelet_detail

// Steps 1–4 (no float pre-test): what intersect_tubelet does once step 0 lets a ray through.
template <class Real = double, CubicMethod Method = kDefaultCubicMethod>
bool intersect_tubelet_exact(const Tubelet& tb, const Vec3f& org, const Vec3f& dir, float tnear, float tfar, TubeletHit& hit) {
  using namespace tubelet_detail;
  const FrameRay<Real> r = frame_ray<Real>(tb, org, dir);
  const bool joint = tb.joint.present();
  if (!joint && beyond_radius_bound(tb, r)) return false;

  FrameHit<Real> best;
  if (joint && spheroid_hit<Real>(tb, r.hx, r.hy, r.f, r.gx, r.gy, r.e, Real(tnear), Real(tfar), best.t, best.n))
    best.v = tb.length;
  const ClipRegion<Real> clip = clip_region(tb, r, Real(tnear), Real(tfar));
  const Sections<Real> sections(tb);
  const WallWindow<Real> window = wall_window(tb, r, clip, sections, best.t);
  if (window.open) nearest_wall_hit<Real, Method>(tb, r, sections, window, best);
  nearest_face_hit(tb, r, clip, sections, Real(tnear), Real(tfar), best);
  if (!(best.t > Real(tnear) && best.t < Real(tfar))) return false;  // no hit: best.t is ∞

  // Step 4: the normal, back in world space.
  using V = Vec3<Real>;
  const V n_world = best.n[0] * V(tb.u1) + best.n[1] * V(tb.u2) + best.n[2] * V(tb.t);
  hit.t = float(best.t);
  if (!(hit.t > tnear && hit.t < tfar)) return false;  // rounding to float may reach an end
  hit.normal = Vec3f(n_world);
  hit.v = float(best.v);
  hit.cap = best.cap;
  return true;
}

// The nearest hit in (tnear, tfar).
template <class Real = double, CubicMethod Method = kDefaultCubicMethod>
bool intersect_tubelet(const Tubelet& tb, const Vec3f& org, const Vec3f& dir, float tnear, float tfar, TubeletHit& hit) {
  if (tubelet_detail::surely_missed(tb, org, dir, tnear, tfar)) return false;
  return intersect_tubelet_exact<Real, Method>(tb, org, dir, tnear, tfar, hit);
}

}  // namespace de
