#include "tests/stability/reference_intersect.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace de::stability {

namespace {

using LD = long double;
using V = Vec3<LD>;

using Form = Sym2<LD>;

// The tubelet and ray in the tubelet's frame, in long double.
struct Local {
  LD hx, hy, f, gx, gy, e;
  Form m0, dm;
  LD vmin, vmax;
  Form M(LD v) const { return {m0.a + v * dm.a, m0.b + v * dm.b, m0.c + v * dm.c}; }
  // F(t) − level, straight from the definition. Beyond the axis range (only the grown tubelet
  // reaches there) the end section continues unchanged: extrapolating a steep M(v) would blow
  // the section up.
  LD F(LD t, LD level) const {
    const LD wx = hx + t * gx, wy = hy + t * gy, v = std::clamp(f + t * e, vmin, vmax);
    return M(v).quad(wx, wy) - level;
  }
};

LD largest_semi_axis_sq(const Form& m) {
  const LD lmin = eigen(m).small;
  return lmin > 0 ? 1 / lmin : std::numeric_limits<LD>::infinity();
}

// Bisects a sign change of F on [a, b] to the last bit.
LD bisect(const Local& L, LD level, LD a, LD b, LD fa) {
  for (int it = 0; it < 400; ++it) {
    const LD m = a + (b - a) / 2;
    if (m <= a || m >= b) break;
    const LD fm = L.F(m, level);
    if (fm == 0) return m;
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return a + (b - a) / 2;
}

}  // namespace

ReferenceHit reference_intersect(const RayCase& ray, LD eta) {
  const Tubelet& tb = ray.tubelet;
  const V ro = V(ray.org) - V(tb.c0), rd(ray.dir), u1(tb.u1), u2(tb.u2), ax(tb.t);
  Local L{dot(ro, u1),
          dot(ro, u2),
          dot(ro, ax),
          dot(rd, u1),
          dot(rd, u2),
          dot(rd, ax),
          {tb.m0.a, tb.m0.b, tb.m0.c},
          {(LD(tb.m1.a) - tb.m0.a) / tb.length, (LD(tb.m1.b) - tb.m0.b) / tb.length, (LD(tb.m1.c) - tb.m0.c) / tb.length},
          tb.vmin,
          tb.vmax};
  const LD level = 1 + eta;
  const LD span = LD(tb.vmax) - LD(tb.vmin);
  const LD eta_axis = eta / 100;
  const LD va = LD(tb.vmin) - eta_axis * span, vb = LD(tb.vmax) + eta_axis * span;

  // Where v ∈ [va, vb], inside (tnear, tfar).
  LD lo = ray.tnear, hi = ray.tfar;
  if (L.e != 0) {
    LD ta = (va - L.f) / L.e, tb_ = (vb - L.f) / L.e;
    if (ta > tb_) std::swap(ta, tb_);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb_);
  } else if (!(L.f >= va && L.f <= vb)) {
    return {};
  }
  // A cylinder bound of our own (not the kernel's), so that the interval is finite.
  const LD R2 = std::max(largest_semi_axis_sq(L.M(L.vmin)), largest_semi_axis_sq(L.M(L.vmax))) * level * (1 + 1e-9L);
  const LD gg = L.gx * L.gx + L.gy * L.gy;
  if (gg > 0) {
    const LD tc = -(L.hx * L.gx + L.hy * L.gy) / gg;
    const LD px = L.hx + tc * L.gx, py = L.hy + tc * L.gy;
    const LD miss2 = R2 - (px * px + py * py);
    if (miss2 < 0) return {};
    const LD half = std::sqrt(miss2 / gg);
    lo = std::max(lo, tc - half);
    hi = std::min(hi, tc + half);
  } else if (L.hx * L.hx + L.hy * L.hy > R2) {
    return {};
  }

  ReferenceHit best;
  best.t = std::numeric_limits<LD>::infinity();
  if (lo <= hi) {
    // Critical points of F from its cubic coefficients (they only split the interval; the
    // roots themselves come from evaluating F directly).
    const LD t0 = (lo + hi) / 2;
    const LD Hx = L.hx + t0 * L.gx, Hy = L.hy + t0 * L.gy, F0 = L.f + t0 * L.e;
    const Form C = L.M(F0);
    const Form B{L.e * L.dm.a, L.e * L.dm.b, L.e * L.dm.c};
    auto bil = [](const Form& m, LD ux, LD uy, LD wx, LD wy) {
      return m.a * ux * wx + m.b * (ux * wy + uy * wx) + m.c * uy * wy;
    };
    const LD a3 = B.quad(L.gx, L.gy);
    const LD a2 = 2 * bil(B, L.gx, L.gy, Hx, Hy) + C.quad(L.gx, L.gy);
    const LD a1 = B.quad(Hx, Hy) + 2 * bil(C, L.gx, L.gy, Hx, Hy);
    std::vector<LD> cuts = {lo};
    const LD qa = 3 * a3, qb = 2 * a2, qc = a1;
    if (qa != 0) {
      const LD disc = qb * qb - 4 * qa * qc;
      if (disc >= 0) {
        const LD q = -(qb + std::copysign(std::sqrt(disc), qb)) / 2;
        for (LD s : {q / qa, q != 0 ? qc / q : -qb / (2 * qa)})
          if (t0 + s > lo && t0 + s < hi) cuts.push_back(t0 + s);
      }
    } else if (qb != 0) {
      const LD s = -qc / qb;
      if (t0 + s > lo && t0 + s < hi) cuts.push_back(t0 + s);
    }
    if (L.e != 0) {  // where the clamping of v starts (F has a kink there)
      for (LD vk : {L.vmin, L.vmax}) {
        const LD tk = (vk - L.f) / L.e;
        if (tk > lo && tk < hi) cuts.push_back(tk);
      }
    }
    cuts.push_back(hi);
    std::sort(cuts.begin(), cuts.end());
    LD fa = L.F(cuts[0], level);
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
      const LD a = cuts[i], b = cuts[i + 1];
      const LD fb = L.F(b, level);
      const bool in_open = [&](LD t) { return t > LD(ray.tnear) && t < LD(ray.tfar); }(a);
      if (fa == 0 && in_open) {
        best = {true, a};
        break;
      }
      if ((fa < 0) != (fb < 0) && fb != 0) {
        best = {true, bisect(L, level, a, b, fa)};
        break;
      }
      if (fb == 0 && b > LD(ray.tnear) && b < LD(ray.tfar)) {
        best = {true, b};
        break;
      }
      fa = fb;
    }
  }
  // End caps: the section discs at the ends of the axis range.
  if (tb.caps != 0 && L.e != 0) {
    for (int end = 0; end < 2; ++end) {
      if (!(tb.caps & (end == 0 ? Tubelet::kCapAtMin : Tubelet::kCapAtMax))) continue;
      const LD vc = end == 0 ? va : vb;
      const LD tcap = (vc - L.f) / L.e;
      if (!(tcap > LD(ray.tnear) && tcap < LD(ray.tfar)) || tcap >= best.t) continue;
      if (L.M(std::clamp(vc, L.vmin, L.vmax)).quad(L.hx + tcap * L.gx, L.hy + tcap * L.gy) <= level) best = {true, tcap};
    }
  }
  if (!best.hit) best.t = 0;
  return best;
}

bool ReferenceResult::first_root_robust() const {
  if (!(exact.hit && grown.hit && shrunk.hit)) return false;
  const LD scale = std::max(std::fabs(exact.t), 1e-30L);
  return std::fabs(shrunk.t - grown.t) <= 1e-3L * scale;
}

ReferenceResult reference_classify(const RayCase& ray, LD eta) {
  return {reference_intersect(ray, 0), reference_intersect(ray, eta), reference_intersect(ray, -eta)};
}

}  // namespace de::stability
