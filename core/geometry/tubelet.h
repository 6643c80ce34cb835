// Elliptic tubelets (paper §4; ARCHITECTURE.md, "Tubelets"): the straight pieces between two
// centre-line samples, whose elliptical section is the linear interpolation of the quadratic
// forms at the two ends, joined to their neighbours at the samples.
//
// A tubelet lives in its own frame (u1, u2, t): t is the axis, u1 and u2 span the section plane
// and are the start ellipse's axes. A point p has local coordinates
//   w = ((p − c0)·u1, (p − c0)·u2)  (in the section plane),   v = (p − c0)·t  (along the axis),
// and lies inside the tubelet iff it is inside the clip region
//   vmin ≤ v ≤ vmax,   v ≥ start.offset + start.tilt·w,   v ≤ end.offset + end.tilt·w
// and wᵀ M(v) w ≤ 1 with the section
//   M(v) = m0 + v·dm for 0 ≤ v ≤ L,   m0 for v < 0,   m1 for v > L,   dm = (m1 − m0)/L,
// where m1 = M_τ is the end section (the next sample's ellipse carried into the plane ⊥ t). This is
// the paper's A(v) = A_σ + v·D restricted to the section plane: the t·tᵀ part of A never
// contributes, since the offset from the axis is ⊥ t. Working in the local frame is what keeps
// the intersection well conditioned far from the origin. Both end forms are stored (not the
// slope dm), each rounded to a positive definite float form, so that every section in between is
// a convex combination of positive definite forms even at radius ratios of 10⁴.
//
// Joints (JointMode): `gap` is the paper's scheme, each segment shortened by ε at both ends.
// `miter` clips the two tubelets of a joint by the plane that bisects their tangents; beyond
// their ends they continue with their end sections (v < 0 or v > L) up to that plane, and since
// the end section is the next sample's ellipse carried over by the rotation that takes one
// tangent to the other, both cut that plane in the same ellipse. `round` ends
// both flat at the sample and fills the bend with a spheroid (the `joint` below) that holds the
// section swept through the bend, as round curves put a sphere at each vertex; miter falls back
// to it at bends sharper than TubeletSettings::max_miter_bend. The faces of the clip region are
// closed (capped) except where `caps` says an element end is left open.
//
// Where two tubelets meet (a joint plane, or the flat face between two pieces of a subdivided
// segment), each reaches a hair beyond the common face (kJoinOverlap of its magnitudes): each
// holds that face in its own float frame, rounded its own way, and a ray lying in the face would
// otherwise fall between the two roundings and see through the tube.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include "core/geometry/element.h"
#include "core/util/sym2.h"
#include "core/util/vec3.h"

namespace de {

enum class JointMode : std::uint8_t { gap, miter, round };
inline constexpr JointMode kDefaultJoints = JointMode::miter;
// The names used by every interface (command line, REST, sessions): "gap", "miter", "round".
std::string_view joint_mode_name(JointMode m);
std::optional<JointMode> parse_joint_mode(std::string_view name);
inline constexpr std::string_view kJointModeNames = "gap, miter or round";

// The form whose unit ellipse has semi-axes r1 along angle θ and r2 along θ + π/2.
Sym2<double> ellipse_form(double theta, double r1, double r2);

// A plane across the axis, in the tubelet frame: v = offset + tilt_x·w_x + tilt_y·w_y.
struct ClipPlane {
  float offset = 0, tilt_x = 0, tilt_y = 0;
  template <class T>
  T v_at(T wx, T wy) const {
    return T(offset) + T(tilt_x) * wx + T(tilt_y) * wy;
  }
};

// A spheroid at the tubelet's end (v = L on the axis): semi-axis a along the in-plane unit
// vector (axis_x, axis_y), c across it. c = 0: none.
struct JointSpheroid {
  float axis_x = 1, axis_y = 0, a = 0, c = 0;
  bool present() const { return c > 0; }
};

struct Tubelet {
  Vec3f c0;                  // centre line at v = 0, relative to the scene's origin
  Vec3f u1, u2, t;           // orthonormal, right-handed frame: t = u1 × u2
  float length = 0;          // L: the sections are interpolated over v ∈ [0, L]
  float vmin = 0, vmax = 0;  // the slab of the clip region (beyond [0, L] only at a mitred joint)
  ClipPlane start{0, 0, 0};  // the clip region's start and end planes
  ClipPlane end{0, 0, 0};
  Sym2<float> m0, m1;         // section forms at v = 0 and v = L (in u1, u2 coordinates)
  float radius_bound = 0;     // ≥ every semi-axis of every section in the clip region
  JointSpheroid joint;        // a round joint at v = L
  std::uint32_t element = 0;  // position of the element in its data set
  std::uint32_t segment = 0;  // which sample pair (k, k+1) of the element it comes from
  // Where it lies along that pair (a subdivided pair has several tubelets): axis position v is
  // at u = pair_u0 + (v / length)·pair_du, u = 0 at sample k and 1 at sample k+1.
  float pair_u0 = 0, pair_du = 1;
  std::uint8_t caps = 0;  // kCapAtMin | kCapAtMax: the start and end faces are closed

  static constexpr std::uint8_t kCapAtMin = 1, kCapAtMax = 2;

  // dm = (m1 − m0)/L, and the section M(v) = m0 + v·dm, constant beyond [0, L].
  template <class T>
  Sym2<T> slope() const {
    return (T(1) / T(length)) * (sym2_cast<T>(m1) - sym2_cast<T>(m0));
  }
  float pair_position(float v) const { return pair_u0 + (v / length) * pair_du; }
  Sym2<double> section(double v) const {
    if (v <= 0) return sym2_cast<double>(m0);
    if (v >= length) return sym2_cast<double>(m1);
    return sym2_cast<double>(m0) + v * slope<double>();
  }
};

// How far, relative to a tubelet's magnitudes (|c0|, length, radius), each tubelet reaches past
// a face it shares with a neighbour: 16 times the float rounding of the face's position.
inline constexpr double kJoinOverlap = 1e-6;

struct Box3f {
  Vec3f lo, hi;
};
inline Box3f box_union(const Box3f& a, const Box3f& b) {
  return {{std::min(a.lo.x, b.lo.x), std::min(a.lo.y, b.lo.y), std::min(a.lo.z, b.lo.z)},
          {std::max(a.hi.x, b.hi.x), std::max(a.hi.y, b.hi.y), std::max(a.hi.z, b.hi.z)}};
}
inline float surface_area(const Box3f& b) {
  const float x = b.hi.x - b.lo.x, y = b.hi.y - b.lo.y, z = b.hi.z - b.lo.z;
  return 2 * (x * y + y * z + z * x);
}

struct TubeletSettings {
  JointMode joints = kDefaultJoints;
  bool closed_ends = true;                       // close each element's ends (gap: each segment's) with flat faces
  double gap_shorten = 0.1;                      // ε of gap joints: each segment keeps v ∈ [εL, (1−ε)L]
  double max_miter_bend = std::numbers::pi / 2;  // sharper bends are joined round (miter mode)
  double min_radius = 1e-4;                      // floor on radii, in cells (radii at extrema may be 0)
  // Sections thinner than 1/max_eccentricity of their width are thickened to it: a flat ribbon
  // (a radius of 0) that turns would otherwise need ever more pieces to keep its width, for a
  // thickness no one can see.
  double max_eccentricity = 200;
  bool subdivide = true;          // split where the section changes too much
  double max_radius_ratio = 1.5;  // ... where a radius changes by more than this factor,
  // unless the change is below this share of the element's largest radius: radii run to zero at
  // the extrema, and the ratio rule alone cut each tip into a dozen pieces too thin to see
  // (half the tubelets of a DNS population).
  double min_radius_change = 0.02;
  double max_rotation = std::numbers::pi / 16;  // ... or the ellipse turns by more than this
  double max_section_deviation = 0.05;          // ... or the interpolated section strays from the turning ellipse
  int max_subdivision_depth = 16;               // each level halves a piece
};

// The tubelets of one element (at position `element_index` in its data set), appended to out,
// with coordinates relative to `origin` (the scene's local frame; differences taken in double).
void append_tubelets(const Element& e, std::uint32_t element_index, const TubeletSettings& s, std::vector<Tubelet>& out,
                     const Vec3d& origin = {0, 0, 0});

// Assembles one tubelet from its end sections: frame (u1 along the start ellipse's first axis),
// start radii, and the end form in that frame; computes the radius bound. Flat ends at vmin and
// vmax; exposed so tests can build exact tubelets (e.g. M_τ = M_σ) without going through samples.
Tubelet make_tubelet(const Vec3d& c0, const Vec3d& axis, const Vec3d& u1, double length, double r1, double r2,
                     const Sym2<double>& m_end, double vmin, double vmax, std::uint8_t caps);

// The largest deviation of the interpolated section (m_a + m_b)/2 from the ellipse m_mid, as a
// fraction of m_mid's radius in any direction: max |ρ_interpolated/ρ_mid − 1|.
double section_deviation(const Sym2<double>& m_a, const Sym2<double>& m_b, const Sym2<double>& m_mid);

// A conservative world-space box: in the local frame every section lies inside the union of
// the two end sections (a convex combination of positive definite forms exceeds 1 wherever both
// do, and beyond [0, L] the sections are the end ones), so the end ellipses swept over the slab
// bound the tubelet; plus the joint spheroid's box.
Box3f tubelet_bounds(const Tubelet& tb);

// Is p (in the tubelet's frame of reference, i.e. relative to the scene origin) inside or on it?
bool tubelet_contains(const Tubelet& tb, const Vec3d& p);

}  // namespace de
