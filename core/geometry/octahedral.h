// Octahedral encoding of unit vectors (protocol/dee-format.md, "Octahedral encoding of q1"):
// two reals in [-1, 1]² per unit vector, uniform precision over the sphere, and every code
// decodes to a unit vector.
#pragma once

#include <cmath>

#include "core/util/vec3.h"

namespace de {

struct Oct2 {
  float u = 0, v = 0;
};

inline double oct_sign(double a) { return a >= 0 ? 1.0 : -1.0; }

inline Oct2 oct_encode(const Vec3d& n) {
  const double l1 = std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z);
  double u = n.x / l1, v = n.y / l1;
  if (n.z < 0) {
    const double fu = (1 - std::fabs(v)) * oct_sign(u);
    const double fv = (1 - std::fabs(u)) * oct_sign(v);
    u = fu;
    v = fv;
  }
  return {float(u), float(v)};
}

inline Vec3d oct_decode(Oct2 e) {
  double x = e.u, y = e.v;
  const double z = 1 - std::fabs(x) - std::fabs(y);
  if (z < 0) {
    const double fx = (1 - std::fabs(y)) * oct_sign(x);
    const double fy = (1 - std::fabs(x)) * oct_sign(y);
    x = fx;
    y = fy;
  }
  return normalize(Vec3d{x, y, z});
}

}  // namespace de
