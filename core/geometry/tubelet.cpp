#include "core/geometry/tubelet.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace de {

Sym2<double> ellipse_form(double theta, double r1, double r2) {
  const double c = std::cos(theta), s = std::sin(theta);
  const double k1 = 1 / (r1 * r1), k2 = 1 / (r2 * r2);
  return {c * c * k1 + s * s * k2, c * s * (k1 - k2), s * s * k1 + c * c * k2};
}

namespace {

// Largest semi-axis of the section at v, from the float form the kernels use: the inverse
// square root of the form's smaller eigenvalue.
double largest_semi_axis(const Tubelet& tb, double v) {
  const double lmin = eigen(tb.section(v)).small;
  return lmin > 0 ? 1 / std::sqrt(lmin) : std::numeric_limits<double>::infinity();
}

// Half extent, along each world axis, of the section ellipse {w : wᵀ M w ≤ 1} in the plane
// spanned by u1, u2: the support function sqrt(aᵀ M⁻¹ a) with a the axis projected on the plane.
Vec3d section_half_extent(const Tubelet& tb, const Sym2<double>& m) {
  const double det = m.a * m.c - m.b * m.b;
  const Sym2<double> inv{m.c / det, -m.b / det, m.a / det};
  const Vec3d u1(tb.u1), u2(tb.u2);
  auto extent = [&](double a1, double a2) { return std::sqrt(std::max(0.0, inv.quad(a1, a2))); };
  return {extent(u1.x, u2.x), extent(u1.y, u2.y), extent(u1.z, u2.z)};
}

// An ellipse as its orientation in a tubelet's section plane and its radii.
struct Section {
  double theta, r1, r2;
};

// The in-plane angle of an ellipse given in 3D by (q1, q2), projected onto the plane ⊥ t of a
// frame (u1, u2, t). Uses whichever axis projects better, so a section plane that is steep
// against the next one still gives a well-defined angle.
double projected_angle(const Vec3d& q1, const Vec3d& q2, const Vec3d& u1, const Vec3d& u2, const Vec3d& t) {
  const Vec3d p1 = q1 - dot(q1, t) * t;
  const Vec3d p2 = q2 - dot(q2, t) * t;
  if (dot(p1, p1) >= dot(p2, p2)) return std::atan2(dot(p1, u2), dot(p1, u1));
  return std::atan2(dot(p2, u2), dot(p2, u1)) - std::numbers::pi / 2;  // q1 = q2 turned back by 90°
}

// Reduces an end section relative to a start one to its least-turning equivalent: ellipse axes
// have no sign (θ ≡ θ + π), and swapping the axes with their radii is the same ellipse
// (θ ≡ θ + π/2 with r1 ↔ r2). Among those, take the one whose radii change least, then the one
// turning least, so that subdivision interpolates what a viewer sees as the shape's motion.
Section least_turning(const Section& from, Section to) {
  auto wrap = [](double a, double period) { return a - period * std::round(a / period); };
  const double d = wrap(to.theta - from.theta, std::numbers::pi);  // (−π/2, π/2]
  const Section same{from.theta + d, to.r1, to.r2};
  const double ds = d - std::copysign(std::numbers::pi / 2, d);    // the swapped representation
  const Section swapped{from.theta + ds, to.r2, to.r1};
  auto change = [&](const Section& s) {
    return std::max(std::fabs(std::log(s.r1 / from.r1)), std::fabs(std::log(s.r2 / from.r2)));
  };
  const double c_same = change(same), c_swapped = change(swapped);
  const double tol = 1e-9;
  if (c_swapped < c_same - tol) return swapped;
  if (c_same < c_swapped - tol) return same;
  return std::fabs(ds) < std::fabs(d) ? swapped : same;
}

double ratio(double a, double b) { return a > b ? a / b : b / a; }

// Rounds a positive definite form to float, keeping it positive definite: for very eccentric
// ellipses rounding alone can make the determinant vanish; shrinking the off-diagonal entry
// towards zero by ulps restores it while moving the ellipse by no more than rounding does.
Sym2<float> positive_definite_float(const Sym2<double>& m) {
  Sym2<float> f = sym2_cast<float>(m);
  for (int i = 0; i < 64 && double(f.a) * f.c - double(f.b) * f.b <= 1e-12 * double(f.a) * f.c; ++i)
    f.b = std::nextafter(f.b, 0.0f) * (1 - 1e-6f);
  return f;
}

}  // namespace

Tubelet make_tubelet(const Vec3d& c0, const Vec3d& axis, const Vec3d& u1_in, double length, double r1,
                     double r2, const Sym2<double>& m_end, double vmin, double vmax, std::uint8_t caps) {
  const Vec3d t = normalize(axis);
  const Vec3d u1 = normalize(u1_in - dot(u1_in, t) * t);
  const Vec3d u2 = cross(t, u1);
  Tubelet tb;
  tb.c0 = Vec3f(c0);
  tb.u1 = Vec3f(u1);
  tb.u2 = Vec3f(u2);
  tb.t = Vec3f(t);
  tb.length = float(length);
  tb.vmin = float(vmin);
  tb.vmax = float(vmax);
  const Sym2<double> m0{1 / (r1 * r1), 0, 1 / (r2 * r2)};
  tb.m0 = positive_definite_float(m0);
  tb.m1 = positive_definite_float(m_end);
  tb.caps = caps;
  // The largest semi-axis over [vmin, vmax] is at an end (the section is inside their union).
  const double bound = std::max(largest_semi_axis(tb, tb.vmin), largest_semi_axis(tb, tb.vmax));
  tb.radius_bound = std::nextafter(float(bound * (1 + 1e-6)), std::numeric_limits<float>::infinity());
  return tb;
}

void append_tubelets(const Element& e, std::uint32_t element_index, const TubeletSettings& s,
                     std::vector<Tubelet>& out) {
  const double eps = std::clamp(s.shorten, 0.0, 0.5);
  auto floor_r = [&](double r) { return std::max(r, s.min_radius); };
  for (std::size_t k = 0; k + 1 < e.samples.size(); ++k) {
    const Sample& a = e.samples[k];
    const Sample& b = e.samples[k + 1];
    const Vec3d axis = b.c - a.c;
    const double length = de::length(axis);
    if (!(length > 0)) continue;
    const Vec3d t = axis / length;
    // The start frame: q1 made exactly ⊥ t (the data model allows a small tolerance).
    const Vec3d u1 = normalize(a.q1 - dot(a.q1, t) * t);
    const Vec3d u2 = cross(t, u1);
    const Section start{0.0, floor_r(a.r1), floor_r(a.r2)};
    const Section end = least_turning(start, {projected_angle(b.q1, b.q2, u1, u2, t), floor_r(b.r1), floor_r(b.r2)});

    // Pieces in the segment's own parameter u ∈ [0, 1]; the rendered part is [ε, 1 − ε].
    auto emit = [&](double ua, const Section& sa, double ub, const Section& sb) {
      const double lo = std::max(ua, eps), hi = std::min(ub, 1 - eps);
      if (!(hi > lo)) return;
      const double piece = (ub - ua) * length;
      std::uint8_t caps = 0;
      if (s.caps && ua <= eps) caps |= Tubelet::kCapAtMin;
      if (s.caps && ub >= 1 - eps) caps |= Tubelet::kCapAtMax;
      const Vec3d piece_u1 = std::cos(sa.theta) * u1 + std::sin(sa.theta) * u2;
      Tubelet tb = make_tubelet(a.c + (ua * length) * t, t, piece_u1, piece, sa.r1, sa.r2,
                                ellipse_form(sb.theta - sa.theta, sb.r1, sb.r2), (lo - ua) * length,
                                (hi - ua) * length, caps);
      tb.element = element_index;
      tb.segment = std::uint32_t(k);
      out.push_back(tb);
    };
    auto split = [&](auto&& self, double ua, const Section& sa, double ub, const Section& sb, int depth) -> void {
      const bool too_different = ratio(sa.r1, sb.r1) > s.max_radius_ratio ||
                                 ratio(sa.r2, sb.r2) > s.max_radius_ratio ||
                                 std::fabs(sb.theta - sa.theta) > s.max_rotation;
      if (!s.subdivide || depth >= s.max_subdivision_depth || !too_different) {
        emit(ua, sa, ub, sb);
        return;
      }
      // The paper's midpoint: interpolated orientation and radii at the piece's centre.
      const double um = 0.5 * (ua + ub);
      const Section sm{0.5 * (sa.theta + sb.theta), 0.5 * (sa.r1 + sb.r1), 0.5 * (sa.r2 + sb.r2)};
      self(self, ua, sa, um, sm, depth + 1);
      self(self, um, sm, ub, sb, depth + 1);
    };
    split(split, 0.0, start, 1.0, end, 0);
  }
}

Box3f tubelet_bounds(const Tubelet& tb) {
  const Vec3d h0 = section_half_extent(tb, tb.section(tb.vmin));
  const Vec3d h1 = section_half_extent(tb, tb.section(tb.vmax));
  const Vec3d h = vmax(h0, h1);
  const Vec3d c0(tb.c0), t(tb.t);
  const Vec3d e0 = c0 + double(tb.vmin) * t, e1 = c0 + double(tb.vmax) * t;
  Vec3d lo = vmin(e0, e1) - h, hi = vmax(e0, e1) + h;
  // Pad for the float rounding of the kernels: relative to the coordinates' magnitude.
  const double scale = std::max({std::fabs(lo.x), std::fabs(lo.y), std::fabs(lo.z), std::fabs(hi.x),
                                 std::fabs(hi.y), std::fabs(hi.z), double(tb.radius_bound)});
  const double pad = 4 * std::numeric_limits<float>::epsilon() * scale;
  lo -= Vec3d{pad, pad, pad};
  hi += Vec3d{pad, pad, pad};
  const float inf = std::numeric_limits<float>::infinity();
  auto down = [&](double x) { float f = float(x); return double(f) > x ? std::nextafter(f, -inf) : f; };
  auto up = [&](double x) { float f = float(x); return double(f) < x ? std::nextafter(f, inf) : f; };
  return {{down(lo.x), down(lo.y), down(lo.z)}, {up(hi.x), up(hi.y), up(hi.z)}};
}

bool tubelet_contains(const Tubelet& tb, const Vec3d& p) {
  const Vec3d r = p - Vec3d(tb.c0);
  const double v = dot(r, Vec3d(tb.t));
  if (!(v >= tb.vmin && v <= tb.vmax)) return false;
  return tb.section(v).quad(dot(r, Vec3d(tb.u1)), dot(r, Vec3d(tb.u2))) <= 1;
}

}  // namespace de
