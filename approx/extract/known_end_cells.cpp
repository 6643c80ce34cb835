#include "approx/extract/known_end_cells.h"

#include <algorithm>
#include <cmath>

namespace de {

KnownEndCells::KnownEndCells(const GridShape& f, const std::vector<PointEnd>& ends, int stride, double tolerance)
    : KnownEndCells(EndsView{f, ends, 0, f.dims[2]}, stride, tolerance, OwnedPlanes{0, f.dims[2]}) {}

KnownEndCells::KnownEndCells(const EndsView& ends, int stride, double tolerance, const OwnedPlanes& owned)
    : f_(ends.f), stride_(stride), tolerance_(tolerance) {
  for (int a = 0; a < 3; ++a) {
    const int n = f_.dims[a];
    // A periodic axis the stride divides closes up: its last cells wrap to the first corners.
    // Otherwise only the cells whose corners all lie inside the grid.
    cells_[a] = f_.periodic && n % stride == 0 ? n / stride : (n - 1) / stride;
  }
  first_cell_ = owned.first / stride;
  held_cells_ = std::max(0, std::min(cells_[2], (owned.end + stride - 1) / stride) - first_cell_);
  cells_held_.resize(std::size_t(cells_[0]) * cells_[1] * std::size_t(held_cells_));
  std::size_t at = 0;
  for (int c = first_cell_; c < first_cell_ + held_cells_; ++c)
    for (int b = 0; b < cells_[1]; ++b)
      for (int a = 0; a < cells_[0]; ++a) {
        if (corners_agree(ends, a, b, c)) cells_held_[at] = ends.at(a * stride_, b * stride_, c * stride_);
        ++at;
      }
}

bool KnownEndCells::corners_agree(const EndsView& ends, int a, int b, int c) const {
  const int o[3] = {a * stride_, b * stride_, c * stride_};
  const PointEnd& origin = ends.at(o[0], o[1], o[2]);
  if (!origin.reached()) return false;
  const Vec3d first(origin.at);
  for (int corner = 1; corner < 8; ++corner) {
    int q[3];
    double wrap[3];  // the corner's image next to the origin lies this far from its grid point
    for (int axis = 0; axis < 3; ++axis) {
      q[axis] = o[axis] + ((corner >> axis) & 1) * stride_;
      wrap[axis] = 0;
      if (q[axis] >= f_.dims[axis]) {  // only on a periodic axis (see the constructor)
        q[axis] -= f_.dims[axis];
        wrap[axis] = f_.dims[axis];
      }
    }
    const PointEnd& point = ends.at(q[0], q[1], q[2]);
    if (!point.reached()) return false;
    const Vec3d e = Vec3d(point.at) + Vec3d{wrap[0], wrap[1], wrap[2]};
    if (!(length(e - first) < tolerance_)) return false;
  }
  return true;
}

bool KnownEndCells::end_from(const Vec3d& p, Vec3d& end) const {
  int cell[3];
  double shift[3];  // whole periods between p and its image in the grid
  for (int axis = 0; axis < 3; ++axis) {
    const double n = f_.dims[axis];
    double x = p[axis];
    shift[axis] = 0;
    if (f_.periodic && !(x >= 0 && x < n)) {
      shift[axis] = n * std::floor(x / n);
      x -= shift[axis];
    }
    if (!(x >= 0)) return false;  // NaN, or outside a non-periodic box
    cell[axis] = int(x) / stride_;
    if (cell[axis] >= cells_[axis]) return false;
  }
  const int c = cell[2] - first_cell_;
  if (c < 0 || c >= held_cells_) throw std::logic_error("KnownEndCells: asked about a cell of another rank");
  const PointEnd& known = cells_held_[(std::size_t(c) * cells_[1] + cell[1]) * cells_[0] + cell[0]];
  if (!known.reached()) return false;
  end = Vec3d(known.at) + Vec3d{shift[0], shift[1], shift[2]};
  return true;
}

std::size_t KnownEndCells::known_cells() const {
  std::size_t n = 0;
  for (const PointEnd& c : cells_held_) n += c.reached();
  return n;
}

}  // namespace de
