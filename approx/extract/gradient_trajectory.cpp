#include "approx/extract/gradient_trajectory.h"

#include "core/util/random.h"

#include <algorithm>
#include <cmath>

namespace de {

namespace {

// Newton's method on ∇φ(p) = 0 (the Jacobian by central differences of the interpolated
// gradient): end points of one extremum then agree to ~1e-9 cells instead of the stepping's
// 1e-2, so which trajectory reached an extremum first no longer matters anywhere.
Vec3d refine_critical_point(const GradientField& g, const Vec3d& start) {
  const double delta = 1e-3;  // cells
  Vec3d p = start;
  for (int it = 0; it < 20; ++it) {
    const Vec3d r = g.gradient(p);
    double J[3][3];  // ∂(∇φ)_a / ∂(index coordinate b)
    for (int b = 0; b < 3; ++b) {
      Vec3d e{0, 0, 0};
      (b == 0 ? e.x : b == 1 ? e.y : e.z) = delta;
      const Vec3d d = (g.gradient(p + e) - g.gradient(p - e)) / (2 * delta);
      J[0][b] = d.x;
      J[1][b] = d.y;
      J[2][b] = d.z;
    }
    const double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                       J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    if (!(std::fabs(det) > 0)) break;
    // Cramer's rule for J·Δ = −r.
    const double b0 = -r.x, b1 = -r.y, b2 = -r.z;
    const Vec3d step{(b0 * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (b1 * J[2][2] - J[1][2] * b2) +
                      J[0][2] * (b1 * J[2][1] - J[1][1] * b2)) / det,
                     (J[0][0] * (b1 * J[2][2] - J[1][2] * b2) - b0 * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                      J[0][2] * (J[1][0] * b2 - b1 * J[2][0])) / det,
                     (J[0][0] * (J[1][1] * b2 - b1 * J[2][1]) - J[0][1] * (J[1][0] * b2 - b1 * J[2][0]) +
                      b0 * (J[1][0] * J[2][1] - J[1][1] * J[2][0])) / det};
    if (!isfinite(step) || length(step) > 0.5) break;
    p += step;
    if (length(step) < 1e-10) break;
  }
  // Keep the refinement only if it stayed by the stepping's end point and made ∇φ smaller.
  if (length(p - start) > 0.1 || !(length(g.gradient(p)) <= length(g.gradient(start)))) return start;
  return p;
}

}  // namespace

bool is_sink(const GradientField& g, const Vec3d& p, int direction) {
  const ScalarField& f = g.field();
  const double h[3] = {f.spacing.x, f.spacing.y, f.spacing.z};
  const double delta = 0.25;  // cells
  Vec3d plus[3], minus[3];
  double div = 0;
  for (int a = 0; a < 3; ++a) {
    Vec3d e{0, 0, 0};
    (a == 0 ? e.x : a == 1 ? e.y : e.z) = delta;
    plus[a] = g.gradient(p + e);
    minus[a] = g.gradient(p - e);
    const double lp = length(plus[a]), lm = length(minus[a]);
    if (lp > 0 && lm > 0) div += direction * (plus[a][a] / lp - minus[a][a] / lm) / 2;
  }
  // δ·div(±∇φ/|∇φ|) is about −3 at a sink, −1 or +1 at a saddle, +3 at a source.
  if (div < -2) return true;
  // Elongated extrema weaken the divergence: then all three leading minors of direction·H decide
  // (Sylvester: direction·H negative definite).
  double H[3][3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) H[a][b] = direction * (plus[b][a] - minus[b][a]) / (2 * delta * h[b]);
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b) H[a][b] = H[b][a] = 0.5 * (H[a][b] + H[b][a]);
  const double m1 = -H[0][0];
  const double m2 = H[0][0] * H[1][1] - H[0][1] * H[1][0];
  const double m3 = H[0][0] * (H[1][1] * H[2][2] - H[1][2] * H[2][1]) - H[0][1] * (H[1][0] * H[2][2] - H[1][2] * H[2][0]) +
                    H[0][2] * (H[1][0] * H[2][1] - H[1][1] * H[2][0]);
  return m1 > 0 && m2 > 0 && -m3 > 0;
}

TrajectoryEnd follow_gradient(const GradientField& g, const Vec3d& start, int direction, const TrajectorySettings& s,
                              std::uint64_t kick_seed, std::vector<Vec3d>* path, double spacing) {
  const ScalarField& f = g.field();
  const Vec3d h{f.spacing.x, f.spacing.y, f.spacing.z};
  const double cell = std::min({h.x, h.y, h.z});
  const Vec3d inv_h{1 / h.x, 1 / h.y, 1 / h.z};
  // A non-periodic field ends at its faces: positions are kept inside the box, and on a face the
  // flow loses its outward component (projected gradient flow), so a trajectory that meets the
  // boundary slides along it to a constrained extremum instead of pushing into it in place.
  auto keep = [&](const Vec3d& p) {
    if (!f.periodic) return Vec3d{std::clamp(p.x, 0.0, f.dims[0] - 1.0), std::clamp(p.y, 0.0, f.dims[1] - 1.0),
                                  std::clamp(p.z, 0.0, f.dims[2] - 1.0)};
    return p;
  };
  // Velocity in index space for unit physical speed along ±∇φ (projected on a face); false
  // where it vanishes.
  auto velocity = [&](const Vec3d& at, Vec3d& v) {
    const Vec3d p = keep(at);
    const Vec3d grad = g.gradient(p);
    Vec3d u{direction * grad.x, direction * grad.y, direction * grad.z};  // physical direction of travel
    if (!f.periodic)
      for (int a = 0; a < 3; ++a) {
        const double hi = f.dims[a] - 1.0;
        if ((p[a] <= 0 && u[a] < 0) || (p[a] >= hi && u[a] > 0)) (a == 0 ? u.x : a == 1 ? u.y : u.z) = 0;
      }
    // The gradient is stored in float, so its squares cannot overflow or underflow a double:
    // a plain square root, several times faster than the three-argument hypot.
    const double len = std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
    if (!(len > 0)) return false;
    const double inv = 1 / len;
    v = {u.x * inv * inv_h.x, u.y * inv * inv_h.y, u.z * inv * inv_h.z};
    return true;
  };
  const double h0 = s.step * cell, hmin = s.min_step * cell;
  TrajectoryEnd end;
  Vec3d p = start;
  double step = h0;
  int run = 0;
  if (path) path->push_back(p);
  // The flow at an accepted step's end, checked there for overshoot, is the next step's first
  // stage: kept rather than evaluated again (a fifth of the gradient lookups).
  Vec3d k1_next;
  bool have_k1 = false;
  for (; end.steps < s.max_steps; ++end.steps) {
    Vec3d k1, k2, k3, k4;
    bool converged = false;
    const bool moving = have_k1 ? (k1 = k1_next, true) : velocity(p, k1);
    have_k1 = false;
    if (!moving) {
      converged = true;  // exactly critical (or a plateau)
    } else if (!velocity(p + (0.5 * step) * k1, k2) || !velocity(p + (0.5 * step) * k2, k3) ||
               !velocity(p + step * k3, k4)) {
      step *= 0.5;
      converged = step < hmin;
    } else {
      // Accept the step unless it overshoots: where the flow at its end (or at an RK4 stage)
      // points backwards, the extremum lies inside it. (The gradient field's zero, not the trilinear φ's highest
      // corner, is the extremum: the two differ by up to half a cell.)
      const Vec3d q = keep(p + (step / 6) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
      Vec3d kq;
      const bool forward = dot(k2, k1) > 0 && dot(k3, k1) > 0 && dot(k4, k1) > 0;  // no stage past it
      if (forward && velocity(q, kq) && dot(kq, k1) > 0) {
        p = q;
        k1_next = kq;
        have_k1 = true;
        if (path && length(p - path->back()) >= spacing) path->push_back(p);
        if (++run >= 4 && step < h0) {  // grow back after a run of accepted steps
          step = std::min(2 * step, h0);
          run = 0;
        }
        continue;
      }
      step *= 0.5;
      run = 0;
      converged = step < hmin;
    }
    if (!converged) continue;
    // At a critical point: the extremum sought, or a saddle / plateau to be kicked off.
    const bool at_edge = !f.periodic && (p.x <= 0.5 || p.y <= 0.5 || p.z <= 0.5 || p.x >= f.dims[0] - 1.5 ||
                                         p.y >= f.dims[1] - 1.5 || p.z >= f.dims[2] - 1.5);
    if (at_edge || is_sink(g, p, direction)) {
      end.reached = true;
      if (!at_edge) p = refine_critical_point(g, p);
      break;
    }
    if (end.kicks >= s.max_kicks) break;
    const std::uint64_t r = splitmix64(kick_seed + 0x51ED27ull * std::uint64_t(++end.kicks));
    const double u = unit_double(r), w = unit_double(splitmix64(r));
    const double z = 2 * u - 1, phi_angle = 6.283185307179586 * w, rr = std::sqrt(std::max(0.0, 1 - z * z));
    p = keep(p + 0.5 * Vec3d{rr * std::cos(phi_angle), rr * std::sin(phi_angle), z});
    step = h0;
  }
  end.position = p;
  if (path && !(path->back() == p)) path->push_back(p);
  return end;
}

}  // namespace de
