// How good an approximation is, per element: the centre-line error against the
// dense isopoint centre curve, how much of the trajectories the tube covers (core's
// point-in-tubelet test), and how far the trajectory points lie from the tube's surface.
#pragma once

#include <vector>

#include "approx/extract/de_extraction.h"
#include "core/geometry/element.h"
#include "core/geometry/tubelet.h"

namespace de {

inline constexpr int kDenseLevels = 256;

struct ElementMetrics {
  double centre_error_max = 0;  // physical
  double centre_error_mean = 0;
  double coverage = 0;                                        // fraction of trajectory points inside the tube
  double surface_distance_p50 = 0, surface_distance_p95 = 0;  // physical, unsigned
  std::size_t points = 0;                                     // trajectory points measured
  std::size_t ellipses = 0;
  // Per trajectory point, the radius scale k (r = k·√λ) at which the tube would contain it
  // (+∞ beyond the tube's ends): its quantile q is the k that covers a fraction q of the points.
  std::vector<float> scale_to_cover;
};

// The approximation's centre at level σ: linear between the samples that bracket σ.
Vec3d approximated_centre(const Element& e, double sigma);

// Unsigned distance from p to the surface of a tubelet: to the nearest point of the section
// boundary at the axis position nearest p (clamped to the tubelet's range).
double surface_distance(const Tubelet& tb, const Vec3d& p);

// The radius scale at which the tubelet would contain p (F = wᵀM(v)w scales by 1/k²); +∞
// beyond its slab.
double scale_to_contain(const Tubelet& tb, const Vec3d& p);

// The paper's tube without its shortening: tubelets from sample to sample, flat ends. Coverage
// and distances are about the shape, not about how a renderer joins the pieces.
inline TubeletSettings unshortened_tubes() {
  TubeletSettings s;
  s.joints = JointMode::gap;
  s.gap_shorten = 0;
  return s;
}

// The isopoint centre at the kDenseLevels levels σ = l/(kDenseLevels − 1): what every
// approximation of the element is compared with (computed once for all δ_e).
std::vector<Vec3d> dense_centre(const std::vector<Trajectory>& trajectories, const Element& approximation);

// Every trajectory point is measured against the whole tube: inside any tubelet, its distance
// from the nearest surface, the least radius scale that holds it (each tubelet is passed by
// only where bounds show it could change none of these).
ElementMetrics measure_element(const std::vector<Trajectory>& trajectories, const Element& approximation,
                               const std::vector<Vec3d>& dense_centre, const TubeletSettings& tubes = unshortened_tubes());
ElementMetrics measure_element(const std::vector<Trajectory>& trajectories, const Element& approximation,
                               const TubeletSettings& tubes = unshortened_tubes());

}  // namespace de
