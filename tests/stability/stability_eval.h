// Measures intersector variants against the long-double reference, per ray family: the
// figures of the stability table (relative t error, false hits and misses, ns per intersection).
#pragma once

#include <string>
#include <vector>

#include "core/geometry/tubelet_intersect.h"
#include "tests/stability/ray_families.h"
#include "tests/stability/reference_intersect.h"

namespace de::stability {

// Hull tolerance of the reference's grown and shrunk tubelets (see reference_intersect.h).
inline constexpr long double kAmbiguityEta = 1e-5L;

using Intersector = bool (*)(const Tubelet&, const Vec3f&, const Vec3f&, float, float, TubeletHit&);

struct Variant {
  std::string name;  // "<precision>/<solver>", e.g. "double/blinn"
  Intersector fn;
};

// The variants compared; the first is the one the renderer uses (kDefaultCubicMethod, double).
const std::vector<Variant>& variants();

struct FamilyStats {
  std::string family, variant;
  std::size_t rays = 0, robust_hits = 0, robust_misses = 0, ambiguous = 0;
  std::size_t false_hits = 0, false_misses = 0;
  std::size_t t_compared = 0;  // robust first hits found by both, where t error is measured
  double rel_t_err_median = 0, rel_t_err_p99 = 0, rel_t_err_max = 0;
  double ns_per_ray = 0;
  double false_hits_per_million() const { return 1e6 * double(false_hits) / double(rays); }
  double false_misses_per_million() const { return 1e6 * double(false_misses) / double(rays); }
};

// The reference for every case (uses all cores).
std::vector<ReferenceResult> reference_all(const std::vector<RayCase>& cases);

FamilyStats evaluate(Family f, const std::vector<RayCase>& cases, const std::vector<ReferenceResult>& refs, const Variant& v,
                     bool timed);

}  // namespace de::stability
