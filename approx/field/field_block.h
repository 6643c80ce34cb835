// A run of z planes of a scalar field: what one rank of a distributed extraction holds of it
// (its own planes and the ghost planes around them, slab_decomposition.h). Planes are numbered
// as in the whole field; on a periodic grid a block may reach past either end, and plane k is
// then plane k mod nz (the wrapped ghosts of the first and last slab).
#pragma once

#include <string>
#include <vector>

#include "approx/field/scalar_field.h"

namespace de {

// Where plane k (0..nz−1) sits in a run of `planes` planes from `first`: k − first, or on a
// periodic grid its image one period on; −1 if the run does not hold it.
inline int plane_slot(int k, int first, int planes, int nz, bool periodic) {
  int at = k - first;
  if (periodic && (at < 0 || at >= planes)) at += at < 0 ? nz : -nz;
  return at >= 0 && at < planes ? at : -1;
}

// Planes first .. first + count − 1, wrapped on a periodic grid.
struct PlaneRun {
  int first = 0, count = 0;
};

struct FieldBlock {
  GridShape shape;             // the whole field's
  int first = 0;               // the first plane held (may be negative on a periodic grid)
  int planes = 0;              // planes held
  std::vector<double> values;  // x fastest, planes first .. first + planes − 1

  // Where plane k (a plane of the whole field, 0..nz−1) is held; −1 if not.
  int slot(int k) const { return plane_slot(k, first, planes, shape.dims[2], shape.periodic); }
  double at(int i, int j, int k) const {
    return values[std::size_t(i) + std::size_t(shape.dims[0]) * (std::size_t(j) + std::size_t(shape.dims[1]) * slot(k))];
  }
};

// Planes first .. first + planes − 1 of f (wrapped on a periodic grid, which must then hold
// them all: planes ≤ nz; on a non-periodic one they must lie inside it).
FieldBlock block_of(const ScalarField& f, int first, int planes);

// As check_field, for the planes a block holds: "" or the first bad value, named by its grid
// point in the whole field.
std::string check_block(const FieldBlock& b);

}  // namespace de
