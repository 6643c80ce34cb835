// The gradient of a scalar field for trajectory integration (paper §3.1): central differences
// at the grid points (one-sided at the edges of a non-periodic grid), trilinearly interpolated
// in between. Positions are in index coordinates (grid point (i, j, k) at (i, j, k)); gradients
// are physical (∂φ/∂x with x = i·dx). On a periodic grid positions may leave the box: they wrap.
#pragma once

#include <vector>

#include "approx/field/scalar_field.h"

namespace de {

class GradientField {
 public:
  explicit GradientField(const ScalarField& f);

  const ScalarField& field() const { return f_; }
  // Trilinear interpolation of φ and of ∇φ at index position p.
  double value(const Vec3d& p) const;
  Vec3d gradient(const Vec3d& p) const;
  // The position folded into the grid: periodic wrap, or clamped to the edges.
  Vec3d fold(const Vec3d& p) const;

 private:
  struct Cell {
    int i0, j0, k0, i1, j1, k1;
    double fx, fy, fz;
  };
  Cell locate(const Vec3d& p) const;

  const ScalarField& f_;
  std::vector<float> g_;  // 3 per grid point, x fastest
};

}  // namespace de
