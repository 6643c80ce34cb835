#include "approx/fit/approximation_metrics.h"

#include "core/util/quantile.h"

#include <algorithm>
#include <cmath>

#include "approx/fit/de_approximation.h"

namespace de {

Vec3d approximated_centre(const Element& e, double sigma) {
  const auto& s = e.samples;
  if (sigma <= s.front().sigma) return s.front().c;
  if (sigma >= s.back().sigma) return s.back().c;
  for (std::size_t k = 0; k + 1 < s.size(); ++k) {
    if (sigma <= s[k + 1].sigma) {
      const double span = s[k + 1].sigma - s[k].sigma;
      const double w = span > 0 ? (sigma - s[k].sigma) / span : 0;
      return s[k].c + w * (s[k + 1].c - s[k].c);
    }
  }
  return s.back().c;
}

double surface_distance(const Tubelet& tb, const Vec3d& p) {
  const Vec3d r0 = p - Vec3d(tb.c0);
  const double v = std::clamp(dot(r0, Vec3d(tb.t)), double(tb.vmin), double(tb.vmax));
  const Vec3d r = r0 - v * Vec3d(tb.t);
  const double wx = dot(r, Vec3d(tb.u1)), wy = dot(r, Vec3d(tb.u2)), axial = dot(r, Vec3d(tb.t));
  const Sym2<double> M = tb.section(v);
  const double F = M.quad(wx, wy);
  double bx, by;
  if (F > 0) {
    const double k = 1 / std::sqrt(F);
    bx = k * wx;
    by = k * wy;
  } else {
    bx = 1 / std::sqrt(M.a);
    by = 0;
  }
  return std::sqrt((wx - bx) * (wx - bx) + (wy - by) * (wy - by) + axial * axial);
}

double scale_to_contain(const Tubelet& tb, const Vec3d& p) {
  const Vec3d r = p - Vec3d(tb.c0);
  const double v = dot(r, Vec3d(tb.t));
  if (!(v >= tb.vmin && v <= tb.vmax)) return std::numeric_limits<double>::infinity();
  return std::sqrt(std::max(0.0, tb.section(v).quad(dot(r, Vec3d(tb.u1)), dot(r, Vec3d(tb.u2)))));
}

namespace {

// The bounds that let most tubelets of an element be passed by for a point. Each is exact in
// real arithmetic and widened by far more than rounding, so a tubelet passed by could not have
// changed any result: the metrics are those of testing every tubelet, bit for bit.
//
// Along the axis (all tubelets at once, one dot product each, in arrays the compiler
// vectorises): beyond the slab a point is neither inside nor given a radius scale (k = ∞), and
// its distance from the surface is at least its distance from the slab.
struct AxialBounds {
  std::vector<double> cx, cy, cz, tx, ty, tz, vmin, vmax;
  // The float frame is orthonormal only to rounding: surface_distance's axial offset
  // (r0 − v_c·t)·t differs from v − v_c by v_c·(t·t − 1).
  std::vector<double> stretch;
  std::vector<double> gap;  // per tubelet, for the point at hand: ≤ its distance; −1 if it has a round joint

  explicit AxialBounds(const std::vector<Tubelet>& tube) {
    for (const Tubelet& tb : tube) {
      cx.push_back(tb.c0.x), cy.push_back(tb.c0.y), cz.push_back(tb.c0.z);
      tx.push_back(tb.t.x), ty.push_back(tb.t.y), tz.push_back(tb.t.z);
      vmin.push_back(tb.vmin), vmax.push_back(tb.vmax);
      const Vec3d t(tb.t);
      stretch.push_back(tb.joint.present() ? -1 : std::fabs(dot(t, t) - 1));
    }
    gap.resize(tube.size());
  }

  void measure(const Vec3d& p) {
    const std::size_t n = gap.size();
    for (std::size_t j = 0; j < n; ++j) {
      const double rx = p.x - cx[j], ry = p.y - cy[j], rz = p.z - cz[j];
      const double v = rx * tx[j] + ry * ty[j] + rz * tz[j];
      const double vc = std::min(std::max(v, vmin[j]), vmax[j]);
      const double slack = 1e-12 * (std::fabs(rx) + std::fabs(ry) + std::fabs(rz) + std::fabs(vc));
      const double g = std::fabs(v - vc) - std::fabs(vc) * stretch[j] - slack;
      gap[j] = stretch[j] < 0 ? -1.0 : g;
    }
  }
};

// Across the axis (for the few tubelets the axial bound leaves): the boundary lies within
// `reach` of the axis, and wᵀM(v)w ≥ |w|²/reach².
struct RadialBound {
  double reach;  // ≥ every semi-axis of every section, so ≥ |b| for every boundary point b
  // surface_distance's in-plane offset (r0 − v_c·t)·u differs from r0·u by v_c·(t·u).
  double skew;

  explicit RadialBound(const Tubelet& tb)
      : reach(double(tb.radius_bound) * (1 + 1e-9)),
        skew(std::hypot(dot(Vec3d(tb.t), Vec3d(tb.u1)), dot(Vec3d(tb.t), Vec3d(tb.u2)))) {}
};

}  // namespace

std::vector<Vec3d> dense_centre(const std::vector<Trajectory>& trajectories, const Element& e) {
  return isopoint_centres(trajectories, e.phi_min, e.phi_max, kDenseLevels);
}

ElementMetrics measure_element(const std::vector<Trajectory>& trajectories, const Element& e, const TubeletSettings& tubes) {
  return measure_element(trajectories, e, dense_centre(trajectories, e), tubes);
}

ElementMetrics measure_element(const std::vector<Trajectory>& trajectories, const Element& e, const std::vector<Vec3d>& centre,
                               const TubeletSettings& tubes) {
  ElementMetrics m;
  m.ellipses = e.samples.size();
  for (int l = 0; l < kDenseLevels; ++l) {
    const double sigma = double(l) / (kDenseLevels - 1);
    const double d = length(centre.at(std::size_t(l)) - approximated_centre(e, sigma));
    m.centre_error_max = std::max(m.centre_error_max, d);
    m.centre_error_mean += d / kDenseLevels;
  }
  std::vector<Tubelet> tube;
  append_tubelets(e, 0, tubes, tube);
  AxialBounds axial(tube);
  std::vector<RadialBound> radial(tube.begin(), tube.end());

  std::vector<double> distances;
  std::size_t inside = 0, nearest = 0;
  for (const Trajectory& t : trajectories) {
    for (const TrajectoryPoint& p : t) {
      bool in = false;
      double d = std::numeric_limits<double>::infinity(), k = d;
      axial.measure(p.position);
      // The tubelet nearest the previous point first: it is most often nearest this one too,
      // and a small d early lets the bounds pass by the rest.
      const std::size_t first = nearest;
      for (std::size_t n = 0; n < tube.size(); ++n) {
        const std::size_t j = n == 0 ? first : (n <= first ? n - 1 : n);
        const double gap = axial.gap[j];
        if (gap > d) continue;  // beyond the slab and farther from it than the nearest surface yet
        const RadialBound& b = radial[j];
        const Tubelet& tb = tube[j];
        const double vmin = tb.vmin, vmax = tb.vmax;
        const Vec3d r0 = p.position - Vec3d(tb.c0);
        const double v = dot(r0, Vec3d(tb.t)), vc = std::clamp(v, vmin, vmax);
        const double wx = dot(r0, Vec3d(tb.u1)), wy = dot(r0, Vec3d(tb.u2)), across = std::sqrt(wx * wx + wy * wy);
        const double slack = 1e-12 * (std::fabs(v) + std::fabs(vc) + b.reach + across);
        // Within rounding of the slab counts as in it: scale_to_contain and tubelet_contains
        // round their own v.
        const bool in_slab = v >= vmin - slack && v <= vmax + slack;
        const double off_axis = std::max(0.0, across - std::fabs(vc) * b.skew - b.reach - slack);
        const double along = std::max(0.0, gap);
        const double d_low = std::sqrt(along * along + off_axis * off_axis) * (1 - 1e-12);
        const bool may_lower_d = d_low <= d;
        const bool may_lower_k = in_slab && across / b.reach * (1 - 1e-12) <= k;
        const bool may_contain = !in && (tb.joint.present() || (in_slab && across <= b.reach * (1 + 1e-9)));
        if (!may_lower_d && !may_lower_k && !may_contain) continue;
        // The tubelet may change a result: measure it.
        in = in || tubelet_contains(tb, p.position);
        const double dj = surface_distance(tb, p.position);
        if (dj < d) nearest = j;
        d = std::min(d, dj);
        k = std::min(k, scale_to_contain(tb, p.position));
      }
      inside += in;
      distances.push_back(d);
      m.scale_to_cover.push_back(float(k));
    }
  }
  m.points = distances.size();
  m.coverage = m.points ? double(inside) / double(m.points) : 0;
  m.surface_distance_p50 = quantile(distances, 0.50);
  m.surface_distance_p95 = quantile(distances, 0.95);
  return m;
}

}  // namespace de
