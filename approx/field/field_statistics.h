// Statistics of a scalar field that put its DEs in scale.
#pragma once

#include "approx/field/scalar_field.h"

namespace de {

// The scalar Taylor microscale λ = sqrt(⟨φ'²⟩ / ⟨(∂φ/∂x)²⟩) (φ' the fluctuation), averaged over
// the three axes, in cells, with derivatives by central differences (one-sided points of a
// non-periodic field's faces are left out). NaN for a constant field.
double taylor_scale_cells(const ScalarField& f);

}  // namespace de
