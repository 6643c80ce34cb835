#include "approx/field/field_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace de {

double taylor_scale_cells(const ScalarField& f) {
  const int nx = f.dims[0], ny = f.dims[1], nz = f.dims[2];
  double mean = 0;
  for (double v : f.values) mean += v / double(f.size());  // divided first: no overflow
  // λ does not change when φ is scaled: working on (φ − mean)/spread keeps the sums of squares
  // finite for any field the readers accept.
  double spread = 0;
  for (double v : f.values) spread = std::max(spread, std::fabs(v - mean));
  if (!(spread > 0)) return std::numeric_limits<double>::quiet_NaN();  // a constant field has none
  auto at = [&](int i, int j, int k) { return (f.at(i, j, k) - mean) / spread; };
  double var = 0, d2 = 0;
  std::size_t count = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double v = at(i, j, k);
        var += v * v;
        if (!f.periodic && (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1)) continue;
        const double gx = 0.5 * (at((i + 1) % nx, j, k) - at((i + nx - 1) % nx, j, k));
        const double gy = 0.5 * (at(i, (j + 1) % ny, k) - at(i, (j + ny - 1) % ny, k));
        const double gz = 0.5 * (at(i, j, (k + 1) % nz) - at(i, j, (k + nz - 1) % nz));
        d2 += (gx * gx + gy * gy + gz * gz) / 3;
        ++count;
      }
  return std::sqrt((var / double(f.size())) / (d2 / double(count)));
}

}  // namespace de
