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
// Robustness, step by step:
// 1. Clip t to where v ∈ [vmin, vmax], to the bounding cylinder |w| ≤ radius_bound and to the
//    elliptic cylinders of the two end sections. Roots are accepted only there, and the interval
//    is finite, which step 2 needs.
// 2. Re-centre the ray at the middle of that interval before forming the coefficients, so that
//    |h| ≤ radius_bound: a camera 10³ cells away no longer costs hᵀCh − 1 its digits.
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
  Vec3f normal;    // outward geometric normal in world space, not normalised
  float v = 0;     // where along the axis (tubelet frame)
  bool cap = false;
};

template <class Real = double, CubicMethod Method = kDefaultCubicMethod>
bool intersect_tubelet(const Tubelet& tb, const Vec3f& org, const Vec3f& dir, float tnear, float tfar,
                       TubeletHit& hit) {
  using V = Vec3<Real>;
  const V ro = V(org) - V(tb.c0);
  const V rd(dir), u1(tb.u1), u2(tb.u2), ax(tb.t);
  const Real hx = dot(ro, u1), hy = dot(ro, u2), f = dot(ro, ax);
  const Real gx = dot(rd, u1), gy = dot(rd, u2), e = dot(rd, ax);
  const Real vmin = tb.vmin, vmax = tb.vmax;

  // Step 1a: the slab vmin ≤ f + t·e ≤ vmax.
  Real lo = tnear, hi = tfar;
  if (e != 0) {
    const Real inv_e = Real(1) / e;
    Real ta = (vmin - f) * inv_e, tb_ = (vmax - f) * inv_e;
    if (ta > tb_) std::swap(ta, tb_);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb_);
  } else if (!(f >= vmin && f <= vmax)) {
    return false;
  }
  // Step 1b: the bounding cylinder |h + t·g| ≤ R, and where the ray comes closest to the axis.
  const Real R = tb.radius_bound;
  const Real gg = gx * gx + gy * gy;
  const Sym2<Real> m0 = sym2_cast<Real>(tb.m0);
  const Sym2<Real> dm = tb.template slope<Real>();
  if (gg > 0) {
    const Real inv_gg = Real(1) / gg;
    const Real tc = -(hx * gx + hy * gy) * inv_gg;
    const Real px = hx + tc * gx, py = hy + tc * gy;  // closest approach to the axis
    const Real miss2 = R * R - (px * px + py * py);
    if (miss2 < 0) return false;
    const Real half = std::sqrt(miss2 * inv_gg);
    lo = std::max(lo, tc - half);
    hi = std::min(hi, tc + half);
    if (!(lo <= hi)) return false;
    // Step 1c: the elliptic cylinders of the two end sections, whose union holds every section
    // (tubelet.h): tighter than the circle for eccentric sections. Solved about tc, where the
    // offset from the axis is at most R, so the quadratics are well conditioned.
    Real elo = std::numeric_limits<Real>::infinity(), ehi = -elo;
    for (const Real v : {vmin, vmax}) {
      const Sym2<Real> M = m0 + v * dm;
      const Real A = M.quad(gx, gy), B = M.bilinear(gx, gy, px, py), C = M.quad(px, py) - Real(1);
      const Real disc = difference_of_products(B, B, A, C);
      if (disc < 0) continue;
      const Real q = -(B + std::copysign(std::sqrt(disc), B));
      Real r0 = q / A, r1 = (q != 0) ? C / q : r0;
      if (r0 > r1) std::swap(r0, r1);
      elo = std::min(elo, r0);
      ehi = std::max(ehi, r1);
    }
    if (!(elo <= ehi)) return false;
    const Real pad = Real(1e-9) * (ehi - elo) + Real(4) * std::numeric_limits<Real>::epsilon() * std::fabs(tc);
    lo = std::max(lo, tc + elo - pad);
    hi = std::min(hi, tc + ehi + pad);
  } else if (hx * hx + hy * hy > R * R) {
    return false;
  }
  if (!(lo <= hi)) return false;

  // Step 2: re-centre at t0, solve for s = t − t0 in [lo − t0, hi − t0].
  const Real t0 = Real(0.5) * (lo + hi);
  const Real Hx = hx + t0 * gx, Hy = hy + t0 * gy, F0 = f + t0 * e;
  const Sym2<Real> Cm = m0 + F0 * dm;
  const Sym2<Real> Bm = e * dm;
  const Real a3 = Bm.quad(gx, gy);
  const Real a2 = Real(2) * Bm.bilinear(gx, gy, Hx, Hy) + Cm.quad(gx, gy);
  const Real a1 = Bm.quad(Hx, Hy) + Real(2) * Cm.bilinear(gx, gy, Hx, Hy);
  const Real a0 = Cm.quad(Hx, Hy) - Real(1);
  const Real slo = lo - t0, shi = hi - t0;

  // Step 3: the nearest root of the hull in range.
  Real best = std::numeric_limits<Real>::infinity();
  if constexpr (Method == CubicMethod::blinn) {
    Real roots[3];
    const int n = solve_cubic_blinn(a3, a2, a1, a0, roots);
    for (int i = 0; i < n; ++i) {
      const Real s = polish_cubic_root(a3, a2, a1, a0, roots[i]);
      if (s >= slo && s <= shi && s < best) best = s;
    }
  } else {
    // t is returned as float: a tolerance of 1e-9 of t (and 1e-12 of the interval) is far below
    // its rounding.
    const Real tol = Real(1e-9) * (std::fabs(t0) + (shi - slo)) + Real(1e-12) * (shi - slo);
    Real s;
    if (first_root_bracketed(a3, a2, a1, a0, slo, shi, tol, s)) best = s;
  }
  bool cap = false;
  Real v_hit = 0;
  if (best < std::numeric_limits<Real>::infinity()) v_hit = F0 + best * e;

  // End caps: flat ellipses in the planes v = vmin and v = vmax.
  if (tb.caps != 0 && e != 0) {
    for (int end = 0; end < 2; ++end) {
      if (!(tb.caps & (end == 0 ? Tubelet::kCapAtMin : Tubelet::kCapAtMax))) continue;
      const Real vc = end == 0 ? vmin : vmax;
      const Real tcap = (vc - f) / e;
      const Real s = tcap - t0;
      if (!(tcap > Real(tnear) && tcap < Real(tfar) && s < best)) continue;
      const Real wx = hx + tcap * gx, wy = hy + tcap * gy;
      const Sym2<Real> Mc = m0 + vc * dm;
      if (Mc.quad(wx, wy) <= Real(1)) {
        best = s;
        v_hit = vc;
        cap = true;
      }
    }
  }
  if (!(best < std::numeric_limits<Real>::infinity())) return false;
  const Real t_hit = t0 + best;
  if (!(t_hit > Real(tnear) && t_hit < Real(tfar))) return false;

  // Step 4: the normal.
  V n_world;
  if (cap) {
    n_world = (v_hit <= Real(0.5) * (vmin + vmax)) ? -ax : ax;
  } else {
    const Real wx = Hx + best * gx, wy = Hy + best * gy;
    const Sym2<Real> M = m0 + v_hit * dm;
    const Real nx = Real(2) * (M.a * wx + M.b * wy);
    const Real ny = Real(2) * (M.b * wx + M.c * wy);
    const Real nz = dm.quad(wx, wy);
    n_world = nx * u1 + ny * u2 + nz * ax;
  }
  hit.t = float(t_hit);
  if (!(hit.t > tnear && hit.t < tfar)) return false;  // rounding to float may reach an end
  hit.normal = Vec3f(n_world);
  hit.v = float(v_hit);
  hit.cap = cap;
  return true;
}

}  // namespace de
