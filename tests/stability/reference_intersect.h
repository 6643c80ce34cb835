// The reference the stability tests measure against: the exact implicit hull of a tubelet,
// evaluated in long double straight from its definition (no cubic coefficients), with every
// root in range bracketed between critical points and bisected to full precision.
//
// Besides the exact answer it answers for a slightly grown and a slightly shrunk tubelet
// (hull at 1 ± η, axis range widened or narrowed by η_axis = η/100 of its length: near a flared
// open end the rim moves fast with the end plane, so the axis band is kept narrower). A ray is a robust hit when
// all three are hit, a robust miss when none is, and ambiguous otherwise: it passes within about
// η/2 of a radius of the surface or the end planes (from outside or, through an open end, from
// inside), where float inputs cannot decide; hit/miss disagreements there are not errors.
#pragma once

#include "core/geometry/tubelet.h"
#include "tests/stability/ray_families.h"

namespace de::stability {

struct ReferenceHit {
  bool hit = false;
  long double t = 0;
};

// Nearest hit of the tubelet with hull threshold 1 + eta and axis range widened by
// eta/100·(vmax − vmin).
ReferenceHit reference_intersect(const RayCase& ray, long double eta = 0);

struct ReferenceResult {
  ReferenceHit exact, grown, shrunk;
  bool robust_hit() const { return exact.hit && grown.hit && shrunk.hit; }
  bool robust_miss() const { return !exact.hit && !grown.hit && !shrunk.hit; }
  // The first crossing itself is well-defined (not a near-tangency followed by a later hit).
  bool first_root_robust() const;
};

ReferenceResult reference_classify(const RayCase& ray, long double eta);

}  // namespace de::stability
