#include "approx/field/scalar_field.h"

#include <cmath>
#include <sstream>

namespace de {

std::string check_field_shape(const std::array<std::int64_t, 3>& dims, const Vec3d& spacing) {
  std::ostringstream m;
  for (int a = 0; a < 3; ++a) {
    if (dims[a] < 2 || dims[a] > kMaxFieldSide) {
      m << "dims[" << a << "] = " << dims[a] << " is outside 2.." << kMaxFieldSide;
      return m.str();
    }
  }
  if (dims[0] * dims[1] * dims[2] > kMaxFieldPoints) {
    m << "dims " << dims[0] << "x" << dims[1] << "x" << dims[2] << " exceed " << kMaxFieldPoints << " points";
    return m.str();
  }
  for (int a = 0; a < 3; ++a) {
    if (!(std::isfinite(spacing[a]) && spacing[a] > 0)) {
      m << "spacing[" << a << "] = " << spacing[a] << " is not a finite positive number";
      return m.str();
    }
  }
  return {};
}

std::string check_field(const ScalarField& f) {
  if (std::string bad = check_field_shape({f.dims[0], f.dims[1], f.dims[2]}, f.spacing); !bad.empty()) return bad;
  if (f.values.size() != f.size()) {
    std::ostringstream m;
    m << "has " << f.values.size() << " values for " << f.size() << " grid points";
    return m.str();
  }
  return check_values(f, f.values, 0);
}

std::string check_values(const GridShape& f, const std::vector<double>& values, int first_plane) {
  const std::size_t nx = std::size_t(f.dims[0]), ny = std::size_t(f.dims[1]);
  for (std::size_t n = 0; n < values.size(); ++n) {
    if (std::isfinite(values[n]) && std::fabs(values[n]) <= kMaxFieldMagnitude) continue;
    const int nz = f.dims[2], k = ((first_plane + int(n / (nx * ny))) % nz + nz) % nz;
    std::ostringstream m;
    m << "value at grid point (" << n % nx << ", " << (n / nx) % ny << ", " << k << ") is " << values[n];
    if (std::isfinite(values[n])) m << ", beyond ±" << kMaxFieldMagnitude << " (gradients would overflow; rescale the field)";
    return m.str();
  }
  return {};
}

}  // namespace de
