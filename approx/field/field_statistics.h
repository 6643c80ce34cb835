// Statistics of a scalar field that put its DEs in scale.
#pragma once

#include <cstdint>
#include <vector>

#include "approx/field/field_block.h"
#include "approx/field/scalar_field.h"

namespace de {

// The scalar Taylor microscale λ = sqrt(⟨φ'²⟩ / ⟨(∂φ/∂x)²⟩) (φ' the fluctuation), averaged over
// the three axes, in cells, with derivatives by central differences (one-sided points of a
// non-periodic field's faces are left out). NaN for a constant field.
double taylor_scale_cells(const ScalarField& f);

// The same in pieces, for ranks that each hold a slab of planes (and one ghost plane on either
// side): every sum is taken plane by plane and the planes' sums are added in plane order, so
// any cut into slabs gives one process's bits. Pass 1 per plane: Σ φ/N and max |φ|...; pass 2,
// with the mean and spread of all planes, the sums of squares.
struct TaylorPlane {
  double mean_part = 0;      // Σ φ/N over the plane (N: points of the whole field)
  double low = 0, high = 0;  // the plane's least and largest φ
};
struct TaylorSquares {
  double var = 0, d2 = 0;   // Σ φ'² and Σ |∇φ'|²/3 of (φ − mean)/spread
  std::uint64_t count = 0;  // points with a central gradient
};
TaylorPlane taylor_plane(const FieldBlock& b, int k);
TaylorSquares taylor_squares(const FieldBlock& b, int k, double mean, double spread);
// From every plane's first pass (in plane order): the mean and spread of the second.
void taylor_mean_spread(const std::vector<TaylorPlane>& planes, double& mean, double& spread);
double taylor_scale_of(const GridShape& f, const std::vector<TaylorSquares>& planes);

}  // namespace de
