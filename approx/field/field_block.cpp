#include "approx/field/field_block.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace de {

FieldBlock block_of(const ScalarField& f, int first, int planes) {
  const int nz = f.dims[2];
  if (planes < 1 || planes > nz || (!f.periodic && (first < 0 || first + planes > nz)))
    throw std::invalid_argument("block_of: planes " + std::to_string(first) + " .. " + std::to_string(first + planes - 1) +
                                " are not in a field of " + std::to_string(nz));
  FieldBlock b{f, first, planes, {}};
  b.values.resize(f.plane_size() * std::size_t(planes));
  for (int s = 0; s < planes; ++s) {
    const int k = ((first + s) % nz + nz) % nz;
    std::copy_n(f.values.begin() + std::ptrdiff_t(f.plane_size() * std::size_t(k)), f.plane_size(),
                b.values.begin() + std::ptrdiff_t(f.plane_size() * std::size_t(s)));
  }
  return b;
}

std::string check_block(const FieldBlock& b) {
  if (b.values.size() != b.shape.plane_size() * std::size_t(b.planes)) {
    std::ostringstream m;
    m << "holds " << b.values.size() << " values for " << b.planes << " planes";
    return m.str();
  }
  return check_values(b.shape, b.values, b.first);
}

}  // namespace de
