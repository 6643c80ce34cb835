// Regions of space that select or cut elements: an axis-aligned box (the elements whose centre
// lines pass through it) and a band between two planes parallel to one plane (a half space or a
// slab: the elements lying within it, and the part of a ray the renderer traces). Computed in
// double on the world coordinates of the centre lines; the renderer moves a band into its local
// frame with `shifted`.
#pragma once

#include <limits>
#include <span>

#include "core/util/vec3.h"

namespace de {

// The closed box lo ≤ p ≤ hi (each coordinate).
struct AxisBox {
  Vec3d lo, hi;
};

// The points p whose signed distance dot(p − point, normal) from the plane lies in [lo, hi]
// (normal of unit length). A clipping plane keeps the side the normal points to: [0, ∞); a slab
// of thickness w about the plane: [−w/2, w/2].
struct PlaneBand {
  Vec3d point, normal{0, 0, 1};
  double lo = 0, hi = std::numeric_limits<double>::infinity();

  double signed_distance(const Vec3d& p) const { return dot(p - point, normal); }
  bool contains(const Vec3d& p) const {
    const double s = signed_distance(p);
    return s >= lo && s <= hi;
  }
  // The same band with its plane's point moved by −offset (for coordinates relative to offset).
  PlaneBand shifted(const Vec3d& offset) const { return {point - offset, normal, lo, hi}; }
};

// A clipping plane through `point` keeping the side `normal` points to, or with `thickness` the
// slab of that thickness centred on the plane. `normal` need not be unit (it must be non-zero).
PlaneBand clip_band(const Vec3d& point, const Vec3d& normal, double thickness = std::numeric_limits<double>::infinity());

// Whether the segment from a to b has a point in the box (its ends and faces included).
bool segment_meets_box(const Vec3d& a, const Vec3d& b, const AxisBox& box);
// Whether the polyline through `points` passes through the box.
bool polyline_meets_box(std::span<const Vec3d> points, const AxisBox& box);
// Whether every point of the polyline lies in the band (it is convex: the vertices decide).
bool polyline_within_band(std::span<const Vec3d> points, const PlaneBand& band);

// The parameters t ≥ 0 at which the ray o + t·d lies in the band: [t0, t1], empty when t0 > t1.
struct RayInterval {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  bool empty() const { return !(t0 <= t1); }
};
RayInterval ray_band_interval(const Vec3d& o, const Vec3d& d, const PlaneBand& band);

}  // namespace de
