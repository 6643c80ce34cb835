// Families of rays and tubelets for the numerical stability tests and de-bench-stability:
// random rays over random tubelets, and the extreme cases of ARCHITECTURE.md, "Tubelets": radius
// ratios to 10⁴, eccentric sections, far from the origin, long and short, parallel, grazing,
// starting on the surface, constant sections.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/tubelet.h"

namespace de::stability {

struct RayCase {
  Tubelet tubelet;
  Vec3f org, dir;
  float tnear = 0, tfar = 0;
};

enum class Family {
  random,            // moderate tubelets as subdivision leaves them, rays from all around
  radius_ratio,      // radius ratio up to 1e4 along one tubelet, radii down to 1e-4 cells
  eccentric,         // r1/r2 up to 1e3
  far_origin,        // tubelets 1e5 cells from the origin
  length,            // tubelet length from 1e-3 to 1e3 cells
  parallel,          // rays along the axis, exactly and within 1e-9..1e-3 rad
  grazing,           // rays tangent to the surface, within 1e-8..1e-2 of it
  surface_start,     // rays starting on the surface in any direction (shadow and AO rays)
  constant_section,  // A_τ = A_σ exactly (the cubic degenerates to a quadratic)
};

const std::vector<Family>& all_families();
std::string family_name(Family f);
std::string family_description(Family f);

// n fresh cases of a family, deterministic for the seed.
std::vector<RayCase> make_family(Family f, std::size_t n, std::uint64_t seed);

}  // namespace de::stability
