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

namespace {

// Unsigned distance from p to the surface of a tubelet: to the nearest point of the section
// boundary at the axis position nearest p (clamped to the tubelet's range).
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

// The radius scale at which the tubelet would contain p: F = wᵀM(v)w scales by 1/k².
double scale_to_contain(const Tubelet& tb, const Vec3d& p) {
  const Vec3d r = p - Vec3d(tb.c0);
  const double v = dot(r, Vec3d(tb.t));
  if (!(v >= tb.vmin && v <= tb.vmax)) return std::numeric_limits<double>::infinity();
  return std::sqrt(std::max(0.0, tb.section(v).quad(dot(r, Vec3d(tb.u1)), dot(r, Vec3d(tb.u2)))));
}

}  // namespace

ElementMetrics measure_element(const std::vector<Trajectory>& trajectories, const Element& e, const TubeletSettings& tubes) {
  ElementMetrics m;
  m.ellipses = e.samples.size();
  for (int l = 0; l < kDenseLevels; ++l) {
    const double sigma = double(l) / (kDenseLevels - 1);
    const double d = length(isopoint_centre(trajectories, e.phi_min, e.phi_max, sigma) - approximated_centre(e, sigma));
    m.centre_error_max = std::max(m.centre_error_max, d);
    m.centre_error_mean += d / kDenseLevels;
  }
  std::vector<Tubelet> tube;
  append_tubelets(e, 0, tubes, tube);
  std::vector<double> distances;
  std::size_t inside = 0;
  for (const Trajectory& t : trajectories) {
    for (const TrajectoryPoint& p : t) {
      bool in = false;
      double d = std::numeric_limits<double>::infinity(), k = d;
      for (const Tubelet& tb : tube) {
        in = in || tubelet_contains(tb, p.position);
        d = std::min(d, surface_distance(tb, p.position));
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
