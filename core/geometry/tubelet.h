// Elliptic tubelets (paper §4; ARCHITECTURE.md, "Tubelets"): the straight pieces between two
// centre-line samples, whose elliptical section is the linear interpolation of the quadratic
// forms at the two ends.
//
// A tubelet lives in its own frame (u1, u2, t): t is the axis, u1 and u2 span the section plane
// and are the start ellipse's axes. A point p has local coordinates
//   w = ((p − c0)·u1, (p − c0)·u2)  (in the section plane),   v = (p − c0)·t  (along the axis),
// and lies inside the tubelet iff vmin ≤ v ≤ vmax and wᵀ M(v) w ≤ 1 with
//   M(v) = m0 + v·dm,   m0 = diag(r1⁻², r2⁻²),   dm = (m1 − m0)/L,
// where m1 = M_τ is the end section (the next sample's ellipse projected onto the plane ⊥ t). This is
// the paper's A(v) = A_σ + v·D restricted to the section plane: the t·tᵀ part of A never
// contributes, since the offset from the axis is ⊥ t. Working in the local frame is what keeps
// the intersection well conditioned far from the origin. Both end forms are stored (not the
// slope dm), each rounded to a positive definite float form, so that every section in between is
// a convex combination of positive definite forms even at radius ratios of 10⁴.
#pragma once

#include <cstdint>
#include <numbers>
#include <vector>

#include "core/geometry/element.h"
#include "core/util/sym2.h"
#include "core/util/vec3.h"

namespace de {

// The form whose unit ellipse has semi-axes r1 along angle θ and r2 along θ + π/2.
Sym2<double> ellipse_form(double theta, double r1, double r2);

struct Tubelet {
  Vec3f c0;                      // centre line at v = 0
  Vec3f u1, u2, t;               // orthonormal, right-handed frame: t = u1 × u2
  float length = 0;              // L: the axis runs over v ∈ [0, L]
  float vmin = 0, vmax = 0;      // the part that is rendered: 0 ≤ vmin < vmax ≤ L
  Sym2<float> m0, m1;            // section forms at v = 0 and v = L (in u1, u2 coordinates)
  float radius_bound = 0;        // ≥ every semi-axis of every section in [vmin, vmax]
  std::uint32_t element = 0;     // position of the element in its data set
  std::uint32_t segment = 0;     // which sample pair (k, k+1) of the element it comes from
  std::uint8_t caps = 0;         // kCapAtMin | kCapAtMax: the ends are closed by flat discs

  static constexpr std::uint8_t kCapAtMin = 1, kCapAtMax = 2;

  // dm = (m1 − m0)/L, and the section M(v) = m0 + v·dm.
  template <class T> Sym2<T> slope() const { return (T(1) / T(length)) * (sym2_cast<T>(m1) - sym2_cast<T>(m0)); }
  Sym2<double> section(double v) const { return sym2_cast<double>(m0) + v * slope<double>(); }
};

struct Box3f {
  Vec3f lo, hi;
};

struct TubeletSettings {
  double shorten = 0.1;                 // ε: each tubelet keeps v ∈ [εL, (1−ε)L] (0 allowed)
  bool caps = false;                    // close each tubelet's ends with flat discs
  double min_radius = 1e-4;             // floor on radii, in cells (radii at extrema may be 0)
  bool subdivide = true;                // split where the section changes too much
  double max_radius_ratio = 1.5;        // ... where a radius changes by more than this factor
  double max_rotation = std::numbers::pi / 16;  // ... or the ellipse turns by more than this
  int max_subdivision_depth = 16;       // each level halves a piece
};

// The tubelets of one element (at position `element_index` in its data set), appended to out.
void append_tubelets(const Element& e, std::uint32_t element_index, const TubeletSettings& s,
                     std::vector<Tubelet>& out);

// Assembles one tubelet from its end sections: frame (u1 along the start ellipse's first axis),
// start radii, and the end form in that frame; computes the radius bound. Exposed so tests can
// build exact tubelets (e.g. M_τ = M_σ) without going through samples.
Tubelet make_tubelet(const Vec3d& c0, const Vec3d& axis, const Vec3d& u1, double length, double r1,
                     double r2, const Sym2<double>& m_end, double vmin, double vmax, std::uint8_t caps);

// A conservative world-space box: in the local frame every section in [vmin, vmax] lies inside
// the union of the two end sections (a convex combination of positive definite forms exceeds 1
// wherever both do), so the end ellipses swept along the axis bound the tubelet.
Box3f tubelet_bounds(const Tubelet& tb);

// Is p inside (or on) the tubelet?
bool tubelet_contains(const Tubelet& tb, const Vec3d& p);

}  // namespace de
