#include "tests/stability/ray_families.h"

#include "core/util/random.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

namespace de::stability {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kInf = std::numeric_limits<float>::infinity();

class Gen {
 public:
  explicit Gen(std::uint64_t seed) : rng_(seed) {}
  double uni(double a = 0, double b = 1) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double log_uni(double lo_exp, double hi_exp) { return std::pow(10.0, uni(lo_exp, hi_exp)); }
  bool coin() { return uni() < 0.5; }
  Vec3d unit() {
    std::normal_distribution<double> g(0, 1);
    return normalize(Vec3d{g(rng_), g(rng_), g(rng_)});
  }
  Vec3d perpendicular(const Vec3d& n) {
    const Vec3d p = unit();
    const Vec3d q = p - dot(p, n) * n;
    return length(q) > 1e-6 ? normalize(q) : any_perpendicular(n);
  }

 private:
  std::mt19937_64 rng_;
};

// What a tubelet of a family looks like, before it is put somewhere.
struct Shape {
  double length, r1, r2, r1_end, r2_end, theta_end;
  double shorten = 0.1;
  bool constant = false;  // the end form is the start form, exactly
};

Tubelet place(Gen& g, const Shape& s, const Vec3d& c0) {
  const Vec3d axis = g.unit();
  const Vec3d u1 = g.perpendicular(axis);
  const Sym2<double> m_end =
      s.constant ? Sym2<double>{1 / (s.r1 * s.r1), 0, 1 / (s.r2 * s.r2)} : ellipse_form(s.theta_end, s.r1_end, s.r2_end);
  return make_tubelet(c0, axis, u1, s.length, s.r1, s.r2, m_end, s.shorten * s.length, (1 - s.shorten) * s.length, 0);
}

// A moderate shape: what subdivision on import leaves (ratio ≤ 1.5, rotation ≤ π/16).
Shape moderate(Gen& g) {
  Shape s;
  s.length = g.log_uni(-1, 2);
  s.r1 = g.log_uni(-1, 1);
  s.r2 = s.r1 / g.log_uni(0, 0.6);
  s.r1_end = s.r1 * std::pow(1.5, g.uni(-1, 1));
  s.r2_end = s.r2 * std::pow(1.5, g.uni(-1, 1));
  s.theta_end = g.uni(-kPi / 16, kPi / 16);
  s.shorten = g.coin() ? 0.1 : 0.0;
  return s;
}

// Local → world for a tubelet (double).
Vec3d to_world(const Tubelet& tb, double wx, double wy, double v) {
  return Vec3d(tb.c0) + wx * Vec3d(tb.u1) + wy * Vec3d(tb.u2) + v * Vec3d(tb.t);
}

// A point near the tubelet: half of them inside its bounding cylinder region.
Vec3d near_point(Gen& g, const Tubelet& tb) {
  const double span = double(tb.vmax) - double(tb.vmin);
  const double v = g.uni(double(tb.vmin) - 0.1 * span, double(tb.vmax) + 0.1 * span);
  const double rho = g.uni(0, 1.3) * tb.radius_bound, phi = g.uni(0, 2 * kPi);
  return to_world(tb, rho * std::cos(phi), rho * std::sin(phi), v);
}

// A point on the surface, and the outward normal there (both world space).
void surface_point(Gen& g, const Tubelet& tb, Vec3d& p, Vec3d& n) {
  const double v = g.uni(double(tb.vmin), double(tb.vmax));
  const double phi = g.uni(0, 2 * kPi);
  const Sym2<double> M = tb.section(v);
  const double cx = std::cos(phi), cy = std::sin(phi);
  const double s = 1 / std::sqrt(M.quad(cx, cy));
  const double wx = s * cx, wy = s * cy;
  p = to_world(tb, wx, wy, v);
  const Sym2<double> dm = tb.slope<double>();
  n = normalize(2 * (M.a * wx + M.b * wy) * Vec3d(tb.u1) + 2 * (M.b * wx + M.c * wy) * Vec3d(tb.u2) +
                dm.quad(wx, wy) * Vec3d(tb.t));
}

// A ray towards `target` from a random direction, from a distance of `dist`.
RayCase aimed(Gen& g, const Tubelet& tb, const Vec3d& target, double dist) {
  const Vec3d d = g.unit();
  return {tb, Vec3f(target - dist * d), Vec3f(d), 0.0f, kInf};
}

double view_distance(Gen& g, const Tubelet& tb) { return (double(tb.radius_bound) + double(tb.length)) * g.log_uni(0.3, 3); }

RayCase make_case(Family f, Gen& g) {
  switch (f) {
    case Family::random: {
      const Tubelet tb = place(g, moderate(g), {g.uni(-200, 200), g.uni(-200, 200), g.uni(-200, 200)});
      return aimed(g, tb, near_point(g, tb), view_distance(g, tb));
    }
    case Family::radius_ratio: {
      Shape s = moderate(g);
      s.length = g.log_uni(-1, 1.5);
      const double small = g.log_uni(-4, -1), ratio = g.log_uni(1, 4);
      const double ecc = g.log_uni(0, 0.3);
      const bool big_at_start = g.coin();
      const double ra = big_at_start ? small * ratio : small, rb = big_at_start ? small : small * ratio;
      s.r1 = ra;
      s.r2 = ra / ecc;
      s.r1_end = rb;
      s.r2_end = rb / ecc;
      const Tubelet tb = place(g, s, {g.uni(-50, 50), g.uni(-50, 50), g.uni(-50, 50)});
      return aimed(g, tb, near_point(g, tb), view_distance(g, tb));
    }
    case Family::eccentric: {
      Shape s = moderate(g);
      const double ecc = g.log_uni(1, 3);
      s.r2 = s.r1 / ecc;
      s.r2_end = s.r1_end / (ecc * std::pow(1.5, g.uni(-1, 1)));
      const Tubelet tb = place(g, s, {g.uni(-50, 50), g.uni(-50, 50), g.uni(-50, 50)});
      return aimed(g, tb, near_point(g, tb), view_distance(g, tb));
    }
    case Family::far_origin: {
      const Vec3d where = 1e5 * g.unit() + Vec3d{g.uni(-100, 100), g.uni(-100, 100), g.uni(-100, 100)};
      const Tubelet tb = place(g, moderate(g), where);
      return aimed(g, tb, near_point(g, tb), std::min(view_distance(g, tb), 1000.0));
    }
    case Family::length: {
      Shape s = moderate(g);
      s.length = g.log_uni(-3, 3);
      s.r1 = g.log_uni(-0.5, 0.5);
      s.r2 = s.r1 / g.log_uni(0, 0.3);
      s.r1_end = s.r1 * std::pow(1.5, g.uni(-1, 1));
      s.r2_end = s.r2 * std::pow(1.5, g.uni(-1, 1));
      const Tubelet tb = place(g, s, {g.uni(-50, 50), g.uni(-50, 50), g.uni(-50, 50)});
      return aimed(g, tb, near_point(g, tb), view_distance(g, tb));
    }
    case Family::parallel: {
      Shape s = moderate(g);
      if (g.coin()) {  // a strongly tapering tube, so that axis-parallel rays do hit its wall
        s.r1_end = s.r1 * g.log_uni(-2, 0);
        s.r2_end = s.r2 * s.r1_end / s.r1;
      }
      const Tubelet tb = place(g, s, {g.uni(-50, 50), g.uni(-50, 50), g.uni(-50, 50)});
      const bool forward = g.coin();
      Vec3d d = forward ? Vec3d(tb.t) : -Vec3d(tb.t);
      if (g.coin()) d = normalize(d + g.log_uni(-9, -3) * g.perpendicular(d));
      const double rho = g.uni(0, 1.2) * tb.radius_bound, phi = g.uni(0, 2 * kPi);
      const double v0 = forward ? double(tb.vmin) - g.log_uni(-2, 1) * tb.length : double(tb.vmax) + g.log_uni(-2, 1) * tb.length;
      const Vec3d o = to_world(tb, rho * std::cos(phi), rho * std::sin(phi), v0);
      return {tb, Vec3f(o), Vec3f(d), 0.0f, kInf};
    }
    case Family::grazing: {
      const Tubelet tb = place(g, moderate(g), {g.uni(-50, 50), g.uni(-50, 50), g.uni(-50, 50)});
      Vec3d p, n;
      surface_point(g, tb, p, n);
      const Vec3d tangent = g.perpendicular(n);
      const Vec3d d = normalize(tangent + (g.coin() ? 1 : -1) * g.log_uni(-8, -2) * n);
      return {tb, Vec3f(p - view_distance(g, tb) * d), Vec3f(d), 0.0f, kInf};
    }
    case Family::surface_start: {
      Shape s = moderate(g);
      const Tubelet tb = place(g, s, {g.uni(-50, 50), g.uni(-50, 50), g.uni(-50, 50)});
      Vec3d p, n;
      surface_point(g, tb, p, n);
      // Shadow and AO rays leave on the outer side; rays inside the tube (seen through the
      // shortening gaps) leave on the inner side: both.
      const Vec3d d = g.unit();
      return {tb, Vec3f(p), Vec3f(d), 1e-4f * tb.radius_bound, kInf};
    }
    case Family::constant_section: {
      Shape s = moderate(g);
      s.constant = true;
      const Tubelet tb = place(g, s, {g.uni(-50, 50), g.uni(-50, 50), g.uni(-50, 50)});
      return aimed(g, tb, near_point(g, tb), view_distance(g, tb));
    }
  }
  throw std::logic_error("unknown family");
}

}  // namespace

const std::vector<Family>& all_families() {
  static const std::vector<Family> f = {Family::random,     Family::radius_ratio,  Family::eccentric,
                                        Family::far_origin, Family::length,        Family::parallel,
                                        Family::grazing,    Family::surface_start, Family::constant_section};
  return f;
}

std::string family_name(Family f) {
  switch (f) {
    case Family::random: return "random";
    case Family::radius_ratio: return "radius_ratio";
    case Family::eccentric: return "eccentric";
    case Family::far_origin: return "far_origin";
    case Family::length: return "length";
    case Family::parallel: return "parallel";
    case Family::grazing: return "grazing";
    case Family::surface_start: return "surface_start";
    case Family::constant_section: return "constant_section";
  }
  return "?";
}

std::string family_description(Family f) {
  switch (f) {
    case Family::random: return "L 0.1-100, r 0.1-10, r1/r2 <= 4, ratio <= 1.5, turn <= pi/16, eps 0 or 0.1";
    case Family::radius_ratio: return "radius ratio 10-1e4 along the tubelet, r down to 1e-4";
    case Family::eccentric: return "r1/r2 = 10-1e3";
    case Family::far_origin: return "tubelets 1e5 cells from the origin, camera <= 1000 away";
    case Family::length: return "L = 1e-3 to 1e3";
    case Family::parallel: return "rays along the axis, exact or within 1e-9..1e-3 rad";
    case Family::grazing: return "tangent rays, 1e-8..1e-2 off the tangent plane";
    case Family::surface_start: return "origin on the surface, any direction, tnear = 1e-4 r";
    case Family::constant_section: return "A_tau = A_sigma exactly";
  }
  return "?";
}

std::vector<RayCase> make_family(Family f, std::size_t n, std::uint64_t seed) {
  Gen g(seed * kGoldenGamma + std::uint64_t(f) + 1);
  std::vector<RayCase> cases;
  cases.reserve(n);
  for (std::size_t i = 0; i < n; ++i) cases.push_back(make_case(f, g));
  return cases;
}

}  // namespace de::stability
