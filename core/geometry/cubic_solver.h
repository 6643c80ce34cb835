// Real roots of polynomials of degree ≤ 3, for the ray–tubelet intersection.
//
// Two cubic solvers, compared in tests/bench/ (de-bench-stability):
// - solve_cubic_blinn: all real roots in closed form, J. F. Blinn, "How to Solve a Cubic
//   Equation, Part 5: Back to Numerics", IEEE CG&A 27(3), 2007 — the paper's choice. It picks,
//   per root, the algebraically equivalent formula that avoids cancellation, and works on the
//   homogeneous form, so a vanishing leading coefficient sends a root to infinity instead of
//   dividing by zero.
// - first_root_bracketed: the smallest root in an interval, by splitting it at the critical
//   points into monotonic pieces and bracketing (in the spirit of C. Yuksel, "High-Performance
//   Polynomial Root Finding for Graphics", HPG 2022).
// Both reduce the degree when leading coefficients are exactly zero.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace de {

// a·b − c·d with one rounding error (Kahan's algorithm with FMA), as in pbrt-v4.
template <class T>
T difference_of_products(T a, T b, T c, T d) {
  const T cd = c * d;
  const T err = std::fma(-c, d, cd);
  const T dop = std::fma(a, b, -cd);
  return dop + err;
}

// a·x² + 2h·x + c = 0 with a ≠ 0: the form ray–quadric set-ups give (h is half the linear
// coefficient, so the discriminant is h² − a·c, formed with one rounding). Returns 0 or 2 real
// roots, ascending in r (a double root twice).
template <class T>
int solve_half_quadratic(T a, T h, T c, T r[2]) {
  const T disc = difference_of_products(h, h, a, c);
  if (!(disc >= 0) || a == 0) return 0;
  // q has no cancellation; the two roots are q/a and c/q.
  const T q = -(h + std::copysign(std::sqrt(disc), h));
  T r0 = q / a;
  T r1 = (q != 0) ? c / q : r0;
  if (r0 > r1) std::swap(r0, r1);
  r[0] = r0;
  r[1] = r1;
  return 2;
}

// a·x² + b·x + c = 0 (any degree ≤ 2). Returns the number of real roots, ascending in r.
// A double root is reported once per multiplicity (two equal entries).
template <class T>
int solve_quadratic(T a, T b, T c, T r[2]) {
  if (a == 0) {
    if (b == 0) return 0;
    r[0] = -c / b;
    return 1;
  }
  return solve_half_quadratic(a, T(0.5) * b, c, r);  // halving is exact: the same roots
}

// a3·x³ + a2·x² + a1·x + a0 = 0. Returns the number of finite real roots, ascending in r.
template <class T>
int solve_cubic_blinn(T a3, T a2, T a1, T a0, T r[3]) {
  if (a3 == 0) return solve_quadratic(a2, a1, a0, r);
  // Blinn's form A x³ + 3B x² + 3C x + D with homogeneous roots (x, w).
  const T A = a3, B = a2 / T(3), C = a1 / T(3), D = a0;
  const T d1 = difference_of_products(A, C, B, B);               // δ1 = AC − B²
  const T d2 = difference_of_products(A, D, B, C);               // δ2 = AD − BC
  const T d3 = difference_of_products(B, D, C, C);               // δ3 = BD − C²
  const T disc = difference_of_products(T(4) * d1, d3, d2, d2);  // Δ = 4δ1δ3 − δ2²
  int n = 0;
  auto emit = [&](T x, T w) {
    if (w != 0) {
      const T root = x / w;
      if (std::isfinite(root)) r[n++] = root;
    }
  };
  if (disc < 0) {
    // One real root. Use the A-side formula when it is better conditioned (B³D ≥ AC³), else the D-side.
    const bool a_side = B * B * B * D >= A * C * C * C;
    const T At = a_side ? A : D;
    const T Cb = a_side ? d1 : d3;
    const T Db = a_side ? T(-2) * B * d1 + A * d2 : -D * d2 + T(2) * C * d3;
    const T T0 = -std::copysign(std::fabs(At), Db) * std::sqrt(-disc);
    const T T1 = -Db + T0;
    const T p = std::cbrt(T1 / T(2));
    const T q = (T1 == T0) ? -p : -Cb / p;
    const T x1 = (Cb <= 0) ? p + q : -Db / (p * p + q * q + Cb);
    if (a_side) emit(x1 - B, A);
    else emit(-D, x1 + C);
  } else {
    // Three real roots (or a multiple one): the largest-magnitude root L from the A side, the
    // smallest S from the D side, and the middle one M from both.
    if (d1 == 0 && d2 == 0 && d3 == 0) {  // triple root
      r[0] = r[1] = r[2] = -B / A;
      return 3;
    }
    const T sq = std::sqrt(disc);
    const T sqrt3 = T(1.7320508075688772935);
    const T CbA = d1, DbA = T(-2) * B * d1 + A * d2;
    const T thA = std::fabs(std::atan2(A * sq, -DbA)) / T(3);
    const T sCA = T(2) * std::sqrt(std::max(-CbA, T(0)));
    const T x1A = sCA * std::cos(thA);
    const T x3A = sCA * (-std::cos(thA) / T(2) - sqrt3 / T(2) * std::sin(thA));
    const T xL = (x1A + x3A > T(2) * B) ? x1A : x3A;
    const T Lx = xL - B, Lw = A;

    const T CbD = d3, DbD = -D * d2 + T(2) * C * d3;
    const T thD = std::fabs(std::atan2(D * sq, -DbD)) / T(3);
    const T sCD = T(2) * std::sqrt(std::max(-CbD, T(0)));
    const T x1D = sCD * std::cos(thD);
    const T x3D = sCD * (-std::cos(thD) / T(2) - sqrt3 / T(2) * std::sin(thD));
    const T xS = (x1D + x3D < T(2) * C) ? x1D : x3D;
    const T Sx = -D, Sw = xS + C;

    const T E = Lw * Sw, F = -Lx * Sw - Lw * Sx, G = Lx * Sx;
    emit(Lx, Lw);
    emit(Sx, Sw);
    emit(C * F - B * G, -B * F + C * E);
    std::sort(r, r + n);
  }
  return n;
}

// Value and derivative of the cubic at x (Horner).
template <class T>
T cubic_value(T a3, T a2, T a1, T a0, T x) {
  return std::fma(std::fma(std::fma(a3, x, a2), x, a1), x, a0);
}
template <class T>
T cubic_slope(T a3, T a2, T a1, T x) {
  return std::fma(std::fma(T(3) * a3, x, T(2) * a2), x, a1);
}

// One Newton step on the cubic, kept only if it lowers |p|. Repairs the last bits that a
// closed-form formula loses to rounding.
template <class T>
T polish_cubic_root(T a3, T a2, T a1, T a0, T x) {
  const T fx = cubic_value(a3, a2, a1, a0, x);
  const T dfx = cubic_slope(a3, a2, a1, x);
  if (dfx == 0 || fx == 0) return x;
  const T y = x - fx / dfx;
  return std::fabs(cubic_value(a3, a2, a1, a0, y)) < std::fabs(fx) ? y : x;
}

// The smallest root of the cubic in [lo, hi], if any (returns false otherwise), to within tol.
// Roots of even multiplicity without a sign change (exact tangency) are not reported.
template <class T>
bool first_root_bracketed(T a3, T a2, T a1, T a0, T lo, T hi, T tol, T& root) {
  if (!(lo <= hi)) return false;
  if (a3 == 0) {  // a quadratic (or less): closed form, no iteration
    T q[2];
    const int m = solve_quadratic(a2, a1, a0, q);
    for (int k = 0; k < m; ++k)
      if (q[k] >= lo && q[k] <= hi) {
        root = q[k];
        return true;
      }
    return false;
  }
  // Split [lo, hi] at the critical points (roots of the derivative) into monotonic pieces.
  T cuts[4];
  int n = 0;
  cuts[n++] = lo;
  T crit[2];
  const int nc = solve_quadratic(T(3) * a3, T(2) * a2, a1, crit);
  for (int i = 0; i < nc; ++i)
    if (crit[i] > lo && crit[i] < hi) cuts[n++] = crit[i];
  cuts[n++] = hi;
  T x0 = cuts[0];
  T f0 = cubic_value(a3, a2, a1, a0, x0);
  for (int i = 1; i < n; ++i) {
    const T x1 = cuts[i];
    const T f1 = cubic_value(a3, a2, a1, a0, x1);
    if (f0 == 0 || (f0 < 0) != (f1 < 0) || f1 == 0) {
      if (f0 == 0) {
        root = x0;
        return true;
      }
      if (f1 == 0 && (f0 < 0) == (f1 < 0)) {
        root = x1;
        return true;
      }
      // Monotonic on [a, b] with a sign change: Newton kept inside the bracket (bisection when
      // a step would leave it) until a step is below tol. It starts from the root of the
      // quadratic part when that lies in the bracket (the cubic term is small on tubelets that
      // subdivision left alone, so one or two steps finish it), else from the secant point.
      T a = x0, b = x1, fa = f0;
      T x = a;
      T q[2];
      for (int k = 0, m = solve_quadratic(a2, a1, a0, q); k < m; ++k)
        if (q[k] > a && q[k] < b) {
          x = q[k];
          break;
        }
      if (x == a) x = a - f0 * (b - a) / (f1 - f0);
      if (!(x > a && x < b)) x = T(0.5) * (a + b);
      for (int it = 0; it < 64; ++it) {
        const T fx = cubic_value(a3, a2, a1, a0, x);
        if (fx == 0) break;
        if ((fx < 0) == (fa < 0)) {
          a = x;
          fa = fx;
        } else {
          b = x;
        }
        const T dfx = cubic_slope(a3, a2, a1, x);
        T next = x - fx / dfx;
        if (!(next > a && next < b)) next = T(0.5) * (a + b);  // also catches dfx == 0
        const T step = next - x;
        x = next;
        if (std::fabs(step) <= tol || b - a <= tol) break;
      }
      root = x;
      return true;
    }
    x0 = x1;
    f0 = f1;
  }
  return false;
}

}  // namespace de
