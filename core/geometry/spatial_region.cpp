#include "core/geometry/spatial_region.h"

#include <algorithm>
#include <cmath>

namespace de {

PlaneBand clip_band(const Vec3d& point, const Vec3d& normal, double thickness) {
  PlaneBand b{point, normalize(normal), 0, std::numeric_limits<double>::infinity()};
  if (std::isfinite(thickness)) {
    b.lo = -0.5 * thickness;
    b.hi = 0.5 * thickness;
  }
  return b;
}

// Liang–Barsky: the segment a + s·(b − a), s ∈ [0, 1], is cut to each axis' slab lo ≤ x ≤ hi
// in turn; it meets the box if something of [0, 1] is left.
bool segment_meets_box(const Vec3d& a, const Vec3d& b, const AxisBox& box) {
  const double from[3] = {a.x, a.y, a.z}, to[3] = {b.x, b.y, b.z};
  const double lo[3] = {box.lo.x, box.lo.y, box.lo.z}, hi[3] = {box.hi.x, box.hi.y, box.hi.z};
  double smin = 0, smax = 1;
  for (int i = 0; i < 3; ++i) {
    const double d = to[i] - from[i];
    if (d == 0) {
      if (from[i] < lo[i] || from[i] > hi[i]) return false;
      continue;
    }
    double s0 = (lo[i] - from[i]) / d, s1 = (hi[i] - from[i]) / d;
    if (s0 > s1) std::swap(s0, s1);
    smin = std::max(smin, s0);
    smax = std::min(smax, s1);
    if (smin > smax) return false;
  }
  return true;
}

bool polyline_meets_box(std::span<const Vec3d> points, const AxisBox& box) {
  if (points.size() == 1) return segment_meets_box(points[0], points[0], box);
  for (std::size_t k = 0; k + 1 < points.size(); ++k)
    if (segment_meets_box(points[k], points[k + 1], box)) return true;
  return false;
}

bool polyline_within_band(std::span<const Vec3d> points, const PlaneBand& band) {
  return !points.empty() && std::all_of(points.begin(), points.end(), [&](const Vec3d& p) { return band.contains(p); });
}

RayInterval ray_band_interval(const Vec3d& o, const Vec3d& d, const PlaneBand& band) {
  // s(t) = s0 + t·sd, the signed distance along the ray; lo ≤ s(t) ≤ hi.
  const double s0 = band.signed_distance(o), sd = dot(d, band.normal);
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (sd == 0) return band.contains(o) ? RayInterval{0, inf} : RayInterval{inf, 0};
  double t0 = (band.lo - s0) / sd, t1 = (band.hi - s0) / sd;
  if (t0 > t1) std::swap(t0, t1);
  return {std::max(t0, 0.0), t1};
}

}  // namespace de
