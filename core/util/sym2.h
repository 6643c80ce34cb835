// Symmetric 2×2 matrices [[a, b], [b, c]]: the quadratic forms of elliptical sections, and the
// covariance of points in a section plane. One closed-form eigen decomposition serves both.
#pragma once

#include <cmath>

namespace de {

template <class T>
struct Sym2 {
  T a{}, b{}, c{};
  // wᵀ M w
  T quad(T x, T y) const { return a * x * x + T(2) * b * x * y + c * y * y; }
  // uᵀ M w
  T bilinear(T ux, T uy, T wx, T wy) const { return a * ux * wx + b * (ux * wy + uy * wx) + c * uy * wy; }
  T det() const { return a * c - b * b; }
  // M⁻¹ (M must be invertible): the form of the dual ellipse, whose quad() is the squared
  // support function of M's ellipse.
  Sym2 inverse() const {
    const T d = det();
    return {c / d, -b / d, a / d};
  }
};
template <class T>
Sym2<T> operator+(const Sym2<T>& m, const Sym2<T>& n) {
  return {m.a + n.a, m.b + n.b, m.c + n.c};
}
template <class T>
Sym2<T> operator-(const Sym2<T>& m, const Sym2<T>& n) {
  return {m.a - n.a, m.b - n.b, m.c - n.c};
}
template <class T, class U>
Sym2<T> sym2_cast(const Sym2<U>& m) {
  return {T(m.a), T(m.b), T(m.c)};
}
template <class T>
Sym2<T> operator*(T s, const Sym2<T>& m) {
  return {s * m.a, s * m.b, s * m.c};
}

// Eigenvalues large ≥ small of a symmetric 2×2 matrix, and the angle θ ∈ [−π/2, π/2] of the
// eigenvector of `large` ((cos θ, sin θ); that of `small` is at θ + π/2). Closed form:
// λ = mean ± hypot((a − c)/2, b), θ = ½·atan2(2b, a − c); hypot keeps it exact for b ≪ a − c.
// In any floating-point type: the long-double references of the tests use it too.
template <class T>
struct Eigen2 {
  T large, small, theta;
};
template <class T>
Eigen2<T> eigen(const Sym2<T>& m) {
  const T mean = (m.a + m.c) / 2, half = std::hypot((m.a - m.c) / 2, m.b);
  return {mean + half, mean - half, std::atan2(2 * m.b, m.a - m.c) / 2};
}

}  // namespace de
