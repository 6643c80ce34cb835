#include "core/geometry/tubelet.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "core/geometry/cubic_solver.h"

namespace de {

std::string_view joint_mode_name(JointMode m) {
  switch (m) {
    case JointMode::gap: return "gap";
    case JointMode::miter: return "miter";
    case JointMode::round: return "round";
  }
  return "miter";
}

std::optional<JointMode> parse_joint_mode(std::string_view name) {
  for (const JointMode m : {JointMode::gap, JointMode::miter, JointMode::round})
    if (name == joint_mode_name(m)) return m;
  return std::nullopt;
}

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
  const Sym2<double> inv = m.inverse();
  const Vec3d u1(tb.u1), u2(tb.u2);
  auto extent = [&](double a1, double a2) { return std::sqrt(std::max(0.0, inv.quad(a1, a2))); };
  return {extent(u1.x, u2.x), extent(u1.y, u2.y), extent(u1.z, u2.z)};
}

// An ellipse as its orientation in a tubelet's section plane and its radii.
struct Section {
  double theta, r1, r2;
};

// Reduces an end section relative to a start one to its least-turning equivalent: ellipse axes
// have no sign (θ ≡ θ + π), and swapping the axes with their radii is the same ellipse
// (θ ≡ θ + π/2 with r1 ↔ r2). Among those, take the one whose radii change least, then the one
// turning least, so that subdivision interpolates what a viewer sees as the shape's motion.
Section least_turning(const Section& from, Section to) {
  auto wrap = [](double a, double period) { return a - period * std::round(a / period); };
  const double d = wrap(to.theta - from.theta, std::numbers::pi);  // (−π/2, π/2]
  const Section same{from.theta + d, to.r1, to.r2};
  const double ds = d - std::copysign(std::numbers::pi / 2, d);  // the swapped representation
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

// The rotation about t_from × t_to that takes unit t_from to unit t_to (the minimal one; about
// any axis ⊥ t_from when they are opposite), applied to x. This is how a section is carried from
// one sample's plane into the next: it keeps the ellipse's shape and its angle to the bend.
Vec3d transport(const Vec3d& t_from, const Vec3d& t_to, const Vec3d& x) {
  const Vec3d k = cross(t_from, t_to);
  const double c = dot(t_from, t_to), s = length(k);
  if (s < 1e-12 && c > 0) return x;
  const Vec3d axis = s < 1e-12 ? any_perpendicular(t_from) : k / s;
  // Rodrigues: x cos φ + (axis × x) sin φ + axis (axis·x)(1 − cos φ).
  return c * x + s * cross(axis, x) + ((1 - c) * dot(axis, x)) * axis;
}

// max {tilt·w : wᵀ M w ≤ 1} = sqrt(tiltᵀ M⁻¹ tilt): how far a tilted plane reaches along the
// axis over a section.
double plane_reach(double tilt_x, double tilt_y, const Sym2<double>& m) {
  const Sym2<double> inv = m.inverse();
  return std::sqrt(std::max(0.0, inv.quad(tilt_x, tilt_y)));
}

// A plane through the axis point v = offset with unit normal n (pointing along +t), in a frame.
ClipPlane clip_plane(const Vec3d& n, const Vec3d& u1, const Vec3d& u2, const Vec3d& t, double offset) {
  const double nt = dot(n, t);
  return {float(offset), float(-dot(n, u1) / nt), float(-dot(n, u2) / nt)};
}

// The spheroid about axis b (in the section plane) holding every turn of the section m about b:
// the revolution of the smallest ellipse aligned with (b, p = t × b) around m. With m written in
// (b, p) coordinates as [[q11, q12], [q12, q22]], the aligned form diag(d1, d2) ⪯ m of largest
// d1·d2 (smallest area) has d1 = q11 − |q12|·√(q11/q22), d2 = q22 − |q12|·√(q22/q11).
JointSpheroid bend_spheroid(const Sym2<double>& m, double bx, double by) {
  const double px = -by, py = bx;
  const double q11 = m.quad(bx, by), q22 = m.quad(px, py), q12 = std::fabs(m.bilinear(bx, by, px, py));
  const double d1 = q11 - q12 * std::sqrt(q11 / q22), d2 = q22 - q12 * std::sqrt(q22 / q11);
  // Rounding may leave d ≤ 0 only for forms at the edge of positive definiteness: fall back to
  // the circle around the largest radius.
  const double rmax = 1 / std::sqrt(std::max(eigen(m).small, 1e-300));
  const double a = d1 > 0 ? 1 / std::sqrt(d1) : rmax, c = d2 > 0 ? 1 / std::sqrt(d2) : rmax;
  const float grow = 1 + 1e-6f;
  return {float(bx), float(by), float(a) * grow, float(c) * grow};
}

// How far the interpolated section at a piece's middle strays from the ellipse that turns with
// it (the "candy wrapper": eccentric sections that turn pinch in between). The reference is the
// ellipse at the middle angle with the radii the interpolation gives when nothing turns, so that
// this measures the turning alone; how the radii change along a piece is bounded by the radius
// ratio (the paper's 1.5 gives at most 5.8% at the middle).
double turning_pinch(const Section& a, const Section& b) {
  auto mean_radius = [](double ra, double rb) { return 1 / std::sqrt(0.5 * (1 / (ra * ra) + 1 / (rb * rb))); };
  return section_deviation(ellipse_form(a.theta, a.r1, a.r2), ellipse_form(b.theta, b.r1, b.r2),
                           ellipse_form(0.5 * (a.theta + b.theta), mean_radius(a.r1, b.r1), mean_radius(a.r2, b.r2)));
}

// Everything of one segment (sample pair k, k+1) the pieces need.
struct Segment {
  std::size_t k = 0;
  Vec3d c;          // start, relative to the scene origin
  Vec3d t, u1, u2;  // axis and the start ellipse's frame
  double length = 0;
  Section start, end;  // end: the next sample's ellipse carried into this frame, least turning
  // The joints at its ends: mitred (a tilted plane with unit normal n), round (a spheroid at the
  // end) or flat.
  bool start_mitred = false, end_mitred = false, end_round = false;
  Vec3d start_normal, end_normal, bend_axis;
};

enum class Joint { flat, miter, round };

// Bend angle between unit tangents.
double bend(const Vec3d& a, const Vec3d& b) { return std::atan2(length(cross(a, b)), dot(a, b)); }

std::vector<Segment> segments_of(const Element& e, const TubeletSettings& s, const Vec3d& origin) {
  // Floors: the radius floor, and a thickness of at least 1/max_eccentricity of the width.
  auto floor_r = [&](double r, double other) { return std::max({r, s.min_radius, other / s.max_eccentricity}); };
  std::vector<Segment> out;
  for (std::size_t k = 0; k + 1 < e.samples.size(); ++k) {
    const Sample& a = e.samples[k];
    const Sample& b = e.samples[k + 1];
    const Vec3d axis = b.c - a.c;
    const double length = de::length(axis);
    if (!(length > 0)) continue;
    Segment g;
    g.k = k;
    g.c = a.c - origin;
    g.t = axis / length;
    g.length = length;
    // The start frame: q1 made exactly ⊥ t (the data model allows a small tolerance).
    g.u1 = normalize(a.q1 - dot(a.q1, g.t) * g.t);
    g.u2 = cross(g.t, g.u1);
    g.start = {0.0, floor_r(a.r1, a.r2), floor_r(a.r2, a.r1)};
    // The next sample's q1 lies ⊥ its own tangent; carry it into this segment's plane.
    const Vec3d t_next = sample_tangent(e, k + 1);
    Vec3d q1 = transport(t_next, g.t, b.q1);
    q1 = q1 - dot(q1, g.t) * g.t;
    g.end = least_turning(g.start, {std::atan2(dot(q1, g.u2), dot(q1, g.u1)), floor_r(b.r1, b.r2), floor_r(b.r2, b.r1)});
    out.push_back(g);
  }
  return out;
}

double largest_radius(const Segment& g) { return std::max({g.start.r1, g.start.r2, g.end.r1, g.end.r2}); }

// Decides each interior joint: gap mode joins none; round mode fills every bend; miter mode
// mitres bends up to max_miter_bend and then, wherever a segment is too short for the planes at
// both its ends (they would cross inside its section, leaving no tube between them), joins its
// sharper joint round instead.
void plan_joints(std::vector<Segment>& segs, const TubeletSettings& s) {
  if (s.joints == JointMode::gap || segs.size() < 2) return;
  std::vector<Joint> joint(segs.size() - 1, Joint::flat);
  std::vector<double> angle(joint.size());
  for (std::size_t j = 0; j < joint.size(); ++j) {
    angle[j] = bend(segs[j].t, segs[j + 1].t);
    if (!(angle[j] > 1e-9)) continue;
    joint[j] = (s.joints == JointMode::miter && angle[j] <= s.max_miter_bend) ? Joint::miter : Joint::round;
  }
  auto normal = [&](std::size_t j) { return normalize(segs[j].t + segs[j + 1].t); };
  auto reach = [&](const Segment& g, const Vec3d& n) {
    const double nt = dot(n, g.t);
    return std::hypot(dot(n, g.u1), dot(n, g.u2)) / nt * largest_radius(g);
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const bool at_start = i > 0 && joint[i - 1] == Joint::miter;
      const bool at_end = i + 1 < segs.size() && joint[i] == Joint::miter;
      const double used = (at_start ? reach(segs[i], normal(i - 1)) : 0) + (at_end ? reach(segs[i], normal(i)) : 0);
      if (used <= 0.9 * segs[i].length) continue;
      const std::size_t sharper = (at_start && (!at_end || angle[i - 1] >= angle[i])) ? i - 1 : i;
      joint[sharper] = Joint::round;
      changed = true;
    }
  }
  for (std::size_t j = 0; j < joint.size(); ++j) {
    if (joint[j] == Joint::miter) {
      segs[j].end_mitred = segs[j + 1].start_mitred = true;
      segs[j].end_normal = segs[j + 1].start_normal = normal(j);
    } else if (joint[j] == Joint::round) {
      segs[j].end_round = true;
      segs[j].bend_axis = normalize(cross(segs[j].t, segs[j + 1].t));
    }
  }
}

// Rounds the radius bound and the slab outwards, so float rounding never cuts the tubelet.
Tubelet finish(Tubelet tb) {
  const double bound = std::max(largest_semi_axis(tb, tb.vmin), largest_semi_axis(tb, tb.vmax));
  tb.radius_bound = std::nextafter(float(bound * (1 + 1e-6)), std::numeric_limits<float>::infinity());
  return tb;
}

}  // namespace

Tubelet make_tubelet(const Vec3d& c0, const Vec3d& axis, const Vec3d& u1_in, double length, double r1, double r2,
                     const Sym2<double>& m_end, double vmin, double vmax, std::uint8_t caps) {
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
  tb.start = {tb.vmin, 0, 0};
  tb.end = {tb.vmax, 0, 0};
  const Sym2<double> m0{1 / (r1 * r1), 0, 1 / (r2 * r2)};
  tb.m0 = positive_definite_float(m0);
  tb.m1 = positive_definite_float(m_end);
  tb.caps = caps;
  return finish(tb);
}

double section_deviation(const Sym2<double>& m_a, const Sym2<double>& m_b, const Sym2<double>& m_mid) {
  // The radius ratio ρ_lin/ρ_mid in direction d is sqrt(dᵀ m_mid d / dᵀ m_lin d); its extremes are
  // the square roots of the generalised eigenvalues λ of det(m_mid − λ·m_lin) = 0.
  const Sym2<double> lin = 0.5 * (m_a + m_b);
  const double qa = lin.det();
  const double qb = -(m_mid.a * lin.c + m_mid.c * lin.a - 2 * m_mid.b * lin.b);
  const double qc = m_mid.det();
  if (!(qa > 0)) return std::numeric_limits<double>::infinity();
  // The roots, ascending, are real for two positive definite forms: none found is a double root
  // that rounding made complex.
  double l[2];
  if (solve_quadratic(qa, qb, qc, l) == 0) l[0] = l[1] = -qb / (2 * qa);
  return std::max(std::fabs(std::sqrt(std::max(l[1], 0.0)) - 1), std::fabs(std::sqrt(std::max(l[0], 0.0)) - 1));
}

namespace {

// What every piece of one segment shares.
struct SegmentCut {
  const Segment& g;
  const TubeletSettings& s;
  std::uint32_t element_index;
  double eps;                     // gap mode renders the segment's u ∈ [ε, 1 − ε]
  double overlap;                 // joined faces overlap their neighbour's (kJoinOverlap)
  bool joined_start, joined_end;  // meets the previous / next segment (not in gap mode)
  double least_change;            // radii closer than this never call for a subdivision
};

// The piece u ∈ [ua, ub] of the segment (its own parameter, 0 to 1) between sections sa and sb;
// nothing where gap mode leaves it out.
std::optional<Tubelet> segment_piece(const SegmentCut& c, double ua, const Section& sa, double ub, const Section& sb) {
  const Segment& g = c.g;
  const double lo = std::max(ua, c.eps), hi = std::min(ub, 1 - c.eps);
  if (!(hi > lo)) return std::nullopt;
  const double L = (ub - ua) * g.length;
  const Vec3d u1 = std::cos(sa.theta) * g.u1 + std::sin(sa.theta) * g.u2;
  const Vec3d u2 = cross(g.t, u1);
  Tubelet tb;
  tb.c0 = Vec3f(g.c + (ua * g.length) * g.t);
  tb.u1 = Vec3f(u1);
  tb.u2 = Vec3f(u2);
  tb.t = Vec3f(g.t);
  tb.length = float(L);
  const Sym2<double> m0{1 / (sa.r1 * sa.r1), 0, 1 / (sa.r2 * sa.r2)};
  const Sym2<double> m1 = ellipse_form(sb.theta - sa.theta, sb.r1, sb.r2);
  tb.m0 = positive_definite_float(m0);
  tb.m1 = positive_definite_float(m1);
  // The slab: the piece's part of the segment, reaching over a joined face by the overlap.
  double vmin = (lo - ua) * g.length, vmax = (hi - ua) * g.length;
  const bool joined_min = lo == ua && (ua > 0 || c.joined_start), joined_max = hi == ub && (ub < 1 || c.joined_end);
  if (joined_min) vmin -= c.overlap;
  if (joined_max) vmax += c.overlap;
  // The joint planes hold for every piece of the segment (a short first piece may not reach
  // across the whole of a tilted plane); the slab of the first and last piece reaches as far
  // beyond its end as the plane does over the end section.
  const double seg_start = -ua * g.length - c.overlap, seg_end = (1 - ua) * g.length + c.overlap;
  if (g.start_mitred) tb.start = clip_plane(g.start_normal, u1, u2, g.t, seg_start);
  if (g.end_mitred) tb.end = clip_plane(g.end_normal, u1, u2, g.t, seg_end);
  tb.vmin = float(vmin);
  tb.vmax = float(vmax);
  if (!g.start_mitred) tb.start = {tb.vmin, 0, 0};
  if (!g.end_mitred) tb.end = {tb.vmax, 0, 0};
  if (g.end_round && ub == 1) tb.joint = bend_spheroid(m1, dot(g.bend_axis, u1), dot(g.bend_axis, u2));
  // Closed ends close every face: inner ones close any crack between neighbours. Open, the
  // inside of the tube shows through the element's ends (and, in gap mode, the gaps).
  tb.caps = c.s.closed_ends ? Tubelet::kCapAtMin | Tubelet::kCapAtMax : 0;
  tb.element = c.element_index;
  tb.segment = std::uint32_t(g.k);
  tb.pair_u0 = float(ua);
  tb.pair_du = float(ub - ua);
  if (g.start_mitred && ua == 0) tb.vmin = float(-(plane_reach(tb.start.tilt_x, tb.start.tilt_y, m0) + c.overlap) * (1 + 1e-5));
  if (g.end_mitred && ub == 1) tb.vmax = float(L + (plane_reach(tb.end.tilt_x, tb.end.tilt_y, m1) + c.overlap) * (1 + 1e-5));
  return finish(tb);
}

// The paper's rules: a piece whose end sections differ too much in radius (ratio and absolute
// change), orientation or the pinch of their interpolation is halved.
bool too_different(const SegmentCut& c, const Section& sa, const Section& sb) {
  const TubeletSettings& s = c.s;
  auto grows = [&](double a, double b) { return ratio(a, b) > s.max_radius_ratio && std::fabs(a - b) > c.least_change; };
  return grows(sa.r1, sb.r1) || grows(sa.r2, sb.r2) || std::fabs(sb.theta - sa.theta) > s.max_rotation ||
         turning_pinch(sa, sb) > s.max_section_deviation;
}

// The pieces of u ∈ [ua, ub], halved at the paper's midpoint (interpolated orientation and radii)
// while too different, to the settings' depth.
void cut_segment(const SegmentCut& c, double ua, const Section& sa, double ub, const Section& sb, int depth,
                 std::vector<Tubelet>& out) {
  if (!c.s.subdivide || depth >= c.s.max_subdivision_depth || !too_different(c, sa, sb)) {
    if (auto tb = segment_piece(c, ua, sa, ub, sb)) out.push_back(*tb);
    return;
  }
  const Section sm{0.5 * (sa.theta + sb.theta), 0.5 * (sa.r1 + sb.r1), 0.5 * (sa.r2 + sb.r2)};
  const double um = 0.5 * (ua + ub);
  cut_segment(c, ua, sa, um, sm, depth + 1, out);
  cut_segment(c, um, sm, ub, sb, depth + 1, out);
}

}  // namespace

void append_tubelets(const Element& e, std::uint32_t element_index, const TubeletSettings& s, std::vector<Tubelet>& out,
                     const Vec3d& origin) {
  std::vector<Segment> segs = segments_of(e, s, origin);
  plan_joints(segs, s);
  const bool gap = s.joints == JointMode::gap;
  double largest = 0;
  for (const Segment& g : segs) largest = std::max(largest, largest_radius(g));
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& g = segs[i];
    const double overlap =
        kJoinOverlap * (std::fabs(g.c.x) + std::fabs(g.c.y) + std::fabs(g.c.z) + 2 * g.length + 4 * largest_radius(g));
    const SegmentCut cut{g,
                         s,
                         element_index,
                         gap ? std::clamp(s.gap_shorten, 0.0, 0.5) : 0.0,
                         overlap,
                         !gap && i > 0,
                         !gap && i + 1 < segs.size(),
                         s.min_radius_change * largest};
    cut_segment(cut, 0.0, g.start, 1.0, g.end, 0, out);
  }
}

namespace {

// max {c·w : wᵀ M w ≤ 1, side·(k·w) ≥ 0} over one end section M: a linear function over half
// an ellipse cut through its centre, for the twelve directions c a wedge's box asks about. What
// depends on M and k alone (the dual form, the chord's end) is set up once.
class HalfEllipse {
 public:
  HalfEllipse(const Sym2<double>& m, double kx, double ky, double side) : inv_(m.inverse()), kx_(side * kx), ky_(side * ky) {
    // The chord the cut leaves: ±p, p along (−k_y, k_x) on the ellipse.
    const double dx = -ky, dy = kx, len = std::sqrt(m.quad(dx, dy));
    px_ = dx / len;
    py_ = dy / len;
  }
  // At the ellipse's own maximiser M⁻¹c / |c|_{M⁻¹} if that lies in the half, else at an end of
  // the chord.
  double max(double cx, double cy) const {
    const double norm = std::sqrt(std::max(0.0, inv_.quad(cx, cy)));
    const double ax = inv_.a * cx + inv_.b * cy, ay = inv_.b * cx + inv_.c * cy;  // norm · the maximiser
    if (norm > 0 && kx_ * ax + ky_ * ay >= 0) return norm;
    return std::fabs(cx * px_ + cy * py_);
  }

 private:
  Sym2<double> inv_;
  double kx_, ky_, px_ = 0, py_ = 0;
};

// The box of a wedge: the part of a tubelet beyond v = 0 (at_start) or v = L, where its end
// section is held constant up to a tilted plane through the axis there. It lies on the side of
// the bend where that plane is beyond the end: between the half of the end ellipse in the plane
// v = 0 (or L) and the same half projected along the axis onto the tilted plane.
void wedge_box(const Tubelet& tb, bool at_start, Vec3d& lo, Vec3d& hi) {
  const ClipPlane& p = at_start ? tb.start : tb.end;
  const double face = at_start ? 0.0 : double(tb.length);
  const double side = at_start ? -1 : 1;  // the half where the plane lies beyond the face
  const HalfEllipse half(sym2_cast<double>(at_start ? tb.m0 : tb.m1), p.tilt_x, p.tilt_y, side);
  const Vec3d c0(tb.c0), u1(tb.u1), u2(tb.u2), t(tb.t);
  for (int j = 0; j < 3; ++j) {
    double l = HUGE_VAL, h = -HUGE_VAL;
    // The flat half at v = face, and the tilted half at v = offset + k·w.
    const double flat_x = u1[j], flat_y = u2[j];
    const double tilt_x = u1[j] + t[j] * p.tilt_x, tilt_y = u2[j] + t[j] * p.tilt_y;
    for (const auto& [cx, cy, base] :
         {std::tuple{flat_x, flat_y, face * t[j]}, std::tuple{tilt_x, tilt_y, double(p.offset) * t[j]}}) {
      h = std::max(h, base + half.max(cx, cy));
      l = std::min(l, base - half.max(-cx, -cy));
    }
    lo = {j == 0 ? c0.x + l : lo.x, j == 1 ? c0.y + l : lo.y, j == 2 ? c0.z + l : lo.z};
    hi = {j == 0 ? c0.x + h : hi.x, j == 1 ? c0.y + h : hi.y, j == 2 ? c0.z + h : hi.z};
  }
}

}  // namespace

Box3f tubelet_bounds(const Tubelet& tb) {
  const Vec3d c0(tb.c0), t(tb.t);
  // The part within [0, L] (clipped to the slab): the end ellipses swept along
  // the axis; the parts beyond it at a mitred end: their wedges. A joined end reaches past
  // [0, L] by its overlap (the plane's offset on the axis): what of the wedge lies on the other
  // half of the section lies within that reach, so the swept part takes it in.
  const double va = std::max(double(tb.vmin), std::min(0.0, double(tb.start.offset)));
  const double vb = std::min(double(tb.vmax), std::max(double(tb.length), double(tb.end.offset)));
  const Vec3d h = vmax(section_half_extent(tb, tb.section(va)), section_half_extent(tb, tb.section(vb)));
  const Vec3d e0 = c0 + va * t, e1 = c0 + vb * t;
  Vec3d lo = vmin(e0, e1) - h, hi = vmax(e0, e1) + h;
  for (const bool at_start : {true, false}) {
    const bool beyond = at_start ? tb.vmin < 0 : tb.vmax > tb.length;
    if (!beyond) continue;
    Vec3d wl, wh;
    wedge_box(tb, at_start, wl, wh);
    lo = vmin(lo, wl);
    hi = vmax(hi, wh);
  }
  if (tb.joint.present()) {
    // Half extent of the spheroid along world axis e: sqrt(c² + (a² − c²)(b·e)²).
    const Vec3d b = double(tb.joint.axis_x) * Vec3d(tb.u1) + double(tb.joint.axis_y) * Vec3d(tb.u2);
    const double a2 = double(tb.joint.a) * tb.joint.a, c2 = double(tb.joint.c) * tb.joint.c;
    const Vec3d centre = c0 + double(tb.length) * t;
    const Vec3d hs{std::sqrt(c2 + (a2 - c2) * b.x * b.x), std::sqrt(c2 + (a2 - c2) * b.y * b.y),
                   std::sqrt(c2 + (a2 - c2) * b.z * b.z)};
    lo = vmin(lo, centre - hs);
    hi = vmax(hi, centre + hs);
  }
  // Pad for the float rounding of the kernels: relative to the coordinates' magnitude.
  const double scale = std::max({std::fabs(lo.x), std::fabs(lo.y), std::fabs(lo.z), std::fabs(hi.x), std::fabs(hi.y),
                                 std::fabs(hi.z), double(tb.radius_bound)});
  const double pad = 4 * std::numeric_limits<float>::epsilon() * scale;
  lo -= Vec3d{pad, pad, pad};
  hi += Vec3d{pad, pad, pad};
  const float inf = std::numeric_limits<float>::infinity();
  auto down = [&](double x) {
    float f = float(x);
    return double(f) > x ? std::nextafter(f, -inf) : f;
  };
  auto up = [&](double x) {
    float f = float(x);
    return double(f) < x ? std::nextafter(f, inf) : f;
  };
  return {{down(lo.x), down(lo.y), down(lo.z)}, {up(hi.x), up(hi.y), up(hi.z)}};
}

bool tubelet_contains(const Tubelet& tb, const Vec3d& p) {
  const Vec3d r = p - Vec3d(tb.c0);
  const double wx = dot(r, Vec3d(tb.u1)), wy = dot(r, Vec3d(tb.u2)), v = dot(r, Vec3d(tb.t));
  if (tb.joint.present()) {
    const double zb = v - tb.length, along = wx * tb.joint.axis_x + wy * tb.joint.axis_y;
    const double across2 = wx * wx + wy * wy + zb * zb - along * along;
    if (along * along / (double(tb.joint.a) * tb.joint.a) + across2 / (double(tb.joint.c) * tb.joint.c) <= 1) return true;
  }
  if (!(v >= tb.vmin && v <= tb.vmax)) return false;
  if (!(v >= tb.start.v_at(wx, wy) && v <= tb.end.v_at(wx, wy))) return false;
  return tb.section(v).quad(wx, wy) <= 1;
}

}  // namespace de
