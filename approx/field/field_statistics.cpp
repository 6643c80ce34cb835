#include "approx/field/field_statistics.h"

#include <cmath>

namespace de {

double taylor_scale_cells(const ScalarField& f) {
  const int nx = f.dims[0], ny = f.dims[1], nz = f.dims[2];
  double mean = 0;
  for (double v : f.values) mean += v;
  mean /= double(f.size());
  double var = 0, d2 = 0;
  std::size_t count = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double v = f.at(i, j, k) - mean;
        var += v * v;
        if (!f.periodic && (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1)) continue;
        const double gx = 0.5 * (f.at((i + 1) % nx, j, k) - f.at((i + nx - 1) % nx, j, k));
        const double gy = 0.5 * (f.at(i, (j + 1) % ny, k) - f.at(i, (j + ny - 1) % ny, k));
        const double gz = 0.5 * (f.at(i, j, (k + 1) % nz) - f.at(i, j, (k + nz - 1) % nz));
        d2 += (gx * gx + gy * gy + gz * gz) / 3;
        ++count;
      }
  return std::sqrt((var / double(f.size())) / (d2 / double(count)));
}

}  // namespace de
