#include "approx/field/field_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace de {

TaylorPlane taylor_plane(const FieldBlock& b, int k) {
  const GridShape& f = b.shape;
  TaylorPlane p;
  p.low = p.high = b.at(0, 0, k);
  const double n = double(f.size());
  for (int j = 0; j < f.dims[1]; ++j)
    for (int i = 0; i < f.dims[0]; ++i) {
      const double v = b.at(i, j, k);
      p.mean_part += v / n;  // divided first: no overflow
      p.low = std::min(p.low, v);
      p.high = std::max(p.high, v);
    }
  return p;
}

void taylor_mean_spread(const std::vector<TaylorPlane>& planes, double& mean, double& spread) {
  mean = 0;
  for (const TaylorPlane& p : planes) mean += p.mean_part;
  // λ does not change when φ is scaled: working on (φ − mean)/spread keeps the sums of squares
  // finite for any field the readers accept.
  spread = 0;
  for (const TaylorPlane& p : planes) spread = std::max({spread, std::fabs(p.low - mean), std::fabs(p.high - mean)});
}

TaylorSquares taylor_squares(const FieldBlock& b, int k, double mean, double spread) {
  const GridShape& f = b.shape;
  const int nx = f.dims[0], ny = f.dims[1], nz = f.dims[2];
  auto at = [&](int i, int j, int kk) { return (b.at(i, j, kk) - mean) / spread; };
  TaylorSquares s;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double v = at(i, j, k);
      s.var += v * v;
      if (!f.periodic && (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1)) continue;
      const double gx = 0.5 * (at((i + 1) % nx, j, k) - at((i + nx - 1) % nx, j, k));
      const double gy = 0.5 * (at(i, (j + 1) % ny, k) - at(i, (j + ny - 1) % ny, k));
      const double gz = 0.5 * (at(i, j, (k + 1) % nz) - at(i, j, (k + nz - 1) % nz));
      s.d2 += (gx * gx + gy * gy + gz * gz) / 3;
      ++s.count;
    }
  return s;
}

double taylor_scale_of(const GridShape& f, const std::vector<TaylorSquares>& planes) {
  double var = 0, d2 = 0;
  std::uint64_t count = 0;
  for (const TaylorSquares& s : planes) {
    var += s.var;
    d2 += s.d2;
    count += s.count;
  }
  return std::sqrt((var / double(f.size())) / (d2 / double(count)));
}

double taylor_scale_cells(const ScalarField& f) {
  const int nz = f.dims[2];
  const std::size_t planes = std::size_t(nz);
  // The planes are the field's own; a periodic field's gradient wraps within them.
  const FieldBlock whole{f, 0, nz, f.values};
  std::vector<TaylorPlane> first(planes);
  for (int k = 0; k < nz; ++k) first[std::size_t(k)] = taylor_plane(whole, k);
  double mean = 0, spread = 0;
  taylor_mean_spread(first, mean, spread);
  if (!(spread > 0)) return std::numeric_limits<double>::quiet_NaN();  // a constant field has none
  std::vector<TaylorSquares> second(planes);
  for (int k = 0; k < nz; ++k) second[std::size_t(k)] = taylor_squares(whole, k, mean, spread);
  return taylor_scale_of(f, second);
}

}  // namespace de
