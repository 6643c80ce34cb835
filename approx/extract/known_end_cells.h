// Trajectory merging for DE extraction: a trajectory that enters a cell whose corner grid points'
// trajectories (in the same direction) all ended at the same extremum stops there and takes
// that extremum, instead of running on to it. The cells are those of a coarse lattice (corners
// every `stride` grid points) whose ends are all known before the trajectories that use them
// start: extraction traces the grid level by level, coarse to fine (de_extraction.cpp), so the
// result does not depend on threads or scheduling.
//
// This is an approximation: a DE boundary that cuts into a cell without separating any of its
// corners (curved on the scale of the cell) is missed. A plane through a cube always separates
// corners, so that needs curvature on the cell's scale and is rare (de_extraction.h says how rare).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "approx/extract/gradient_trajectory.h"

namespace de {

// Where one of a grid point's trajectories ended (index coordinates, unwrapped: continuous from
// the grid point), NaN where it reached no end. Extraction traces one direction at a time
// (level_tracing.h), so a grid point holds one of these, not both. Float: positions are within a
// few boxes of the origin, and the merge radius and period rounding need far less.
struct PointEnd {
  Vec3f at{std::numeric_limits<float>::quiet_NaN(), 0, 0};
  bool reached() const { return !std::isnan(at.x); }
};

// The ends a rank knows: those of its own planes (from plane `first`, x fastest) and of one
// ghost plane past them, its upper neighbour's first (or, on a periodic grid, plane 0).
struct EndsView {
  const GridShape& f;
  const std::vector<PointEnd>& own;
  int first = 0, planes = 0;
  const std::vector<PointEnd>* ghost = nullptr;  // one plane, or null
  int ghost_plane = -1;

  const PointEnd& at(int i, int j, int k) const {
    const std::size_t in_plane = std::size_t(i) + std::size_t(f.dims[0]) * std::size_t(j);
    if (k >= first && k < first + planes) return own[f.plane_size() * std::size_t(k - first) + in_plane];
    if (!ghost || k != ghost_plane) throw std::logic_error("EndsView: plane " + std::to_string(k) + " is not held");
    return (*ghost)[in_plane];
  }
};

class KnownEndCells final : public KnownEnds {
 public:
  // Cells of the lattice with corners every `stride` points, for the direction the ends are of:
  // a cell is known when all its corners reached an end and those ends lie within `tolerance`
  // cells of each other (seen from the cell, across a periodic wrap). Only the cells whose
  // lower z corners lie on the planes `owned`, which must be multiples of the stride (a rank's
  // slab, slab_decomposition.h): end_from() is asked about positions there only. The cells
  // keep copies of the ends they need.
  KnownEndCells(const EndsView& ends, int stride, double tolerance, const OwnedPlanes& owned);
  // All of them, from the ends of every grid point.
  KnownEndCells(const GridShape& f, const std::vector<PointEnd>& ends, int stride, double tolerance);

  // The end of a trajectory at unwrapped position p, if p lies in a known cell: the cell's
  // origin corner's end, shifted by the periods between that corner and p's image of the cell.
  bool end_from(const Vec3d& p, Vec3d& end) const override;

  std::size_t known_cells() const;  // for tests and statistics

 private:
  bool corners_agree(const EndsView& ends, int a, int b, int c) const;

  GridShape f_;
  int stride_;
  double tolerance_;
  int cells_[3];        // cells along each axis of the whole grid
  int first_cell_ = 0;  // the z cells held: first_cell_ .. first_cell_ + held_cells_ − 1
  int held_cells_ = 0;
  std::vector<PointEnd> cells_held_;  // x fastest: the origin corner's end where known, else NaN
};

}  // namespace de
