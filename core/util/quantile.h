// Quantiles of samples, the one definition every report and metric uses: the sample of rank
// round(q·(n−1)) in sorted order (nearest rank, no interpolation), so a quantile is always a
// value that occurred.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace de {

// The quantile q ∈ [0, 1] of values; reorders them. 0 for no values (an empty report row).
template <class T>
double quantile(std::vector<T>& values, double q) {
  if (values.empty()) return 0;
  const double clamped = std::clamp(q, 0.0, 1.0);
  const auto k = std::size_t(std::lround(clamped * double(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  return double(values[k]);
}

// The median; takes a copy.
template <class T>
double median(std::vector<T> values) {
  return quantile(values, 0.5);
}

}  // namespace de
