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
                      J[0][2] * (b1 * J[2][1] - J[1][1] * b2)) /
                         det,
                     (J[0][0] * (b1 * J[2][2] - J[1][2] * b2) - b0 * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                      J[0][2] * (J[1][0] * b2 - b1 * J[2][0])) /
                         det,
                     (J[0][0] * (J[1][1] * b2 - b1 * J[2][1]) - J[0][1] * (J[1][0] * b2 - b1 * J[2][0]) +
                      b0 * (J[1][0] * J[2][1] - J[1][1] * J[2][0])) /
                         det};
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

namespace {

// One trajectory, a step at a time: advance() takes one RK4 step (accepted or halved) or deals
// with a critical point, until done().
class Stepper {
 public:
  Stepper(const GradientField& g, const Vec3d& start, int direction, const TrajectorySettings& s, std::uint64_t kick_seed,
          std::vector<Vec3d>* path, double spacing, const KnownEnds* known)
      : g_(g), f_(g.field()), s_(s), direction_(direction), kick_seed_(kick_seed), path_(path), spacing_(spacing), known_(known),
        sampler_(g), p_(start) {
    const double cell = std::min({f_.spacing.x, f_.spacing.y, f_.spacing.z});
    inv_h_ = {1 / f_.spacing.x, 1 / f_.spacing.y, 1 / f_.spacing.z};
    h0_ = s.step * cell;
    hmin_ = s.min_step * cell;
    step_ = h0_;
    if (path_) path_->push_back(p_);
  }

  bool done() const { return done_; }
  const TrajectoryEnd& end() const { return end_; }

  void advance() {
    if (end_.steps >= s_.max_steps) return stop();
    Vec3d k1, k2, k3, k4;
    const bool moving = have_k1_ ? (k1 = k1_next_, true) : velocity(p_, k1);
    have_k1_ = false;
    if (!moving) return critical_point();  // exactly critical (or a plateau)
    if (!velocity(p_ + (0.5 * step_) * k1, k2) || !velocity(p_ + (0.5 * step_) * k2, k3) || !velocity(p_ + step_ * k3, k4))
      return halve(false);
    // Accept the step unless it overshoots: where the flow at its end (or at an RK4 stage)
    // points backwards, the extremum lies inside it. (The gradient field's zero, not the
    // trilinear φ's highest corner, is the extremum: the two differ by up to half a cell.)
    const Vec3d q = keep(p_ + (step_ / 6) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
    Vec3d kq;
    const bool forward = dot(k2, k1) > 0 && dot(k3, k1) > 0 && dot(k4, k1) > 0;  // no stage past it
    if (!(forward && velocity(q, kq) && dot(kq, k1) > 0)) return halve(true);
    accept(q, kq);
  }

 private:
  // A non-periodic field ends at its faces: positions are kept inside the box, and on a face the
  // flow loses its outward component (projected gradient flow), so a trajectory that meets the
  // boundary slides along it to a constrained extremum instead of pushing into it in place.
  Vec3d keep(const Vec3d& p) const {
    if (!f_.periodic)
      return Vec3d{std::clamp(p.x, 0.0, f_.dims[0] - 1.0), std::clamp(p.y, 0.0, f_.dims[1] - 1.0),
                   std::clamp(p.z, 0.0, f_.dims[2] - 1.0)};
    return p;
  }

  // Velocity in index space for unit physical speed along ±∇φ (projected on a face); false
  // where it vanishes.
  bool velocity(const Vec3d& at, Vec3d& v) {
    const Vec3d p = keep(at);
    const Vec3d grad = sampler_.gradient(p);
    Vec3d u{direction_ * grad.x, direction_ * grad.y, direction_ * grad.z};  // physical direction of travel
    if (!f_.periodic)
      for (int a = 0; a < 3; ++a) {
        const double hi = f_.dims[a] - 1.0;
        if ((p[a] <= 0 && u[a] < 0) || (p[a] >= hi && u[a] > 0)) (a == 0 ? u.x : a == 1 ? u.y : u.z) = 0;
      }
    // The gradient is stored in float, so its squares cannot overflow or underflow a double:
    // a plain square root, several times faster than the three-argument hypot.
    const double len = std::sqrt(u.x * u.x + u.y * u.y + u.z * u.z);
    if (!(len > 0)) return false;
    const double inv = 1 / len;
    v = {u.x * inv * inv_h_.x, u.y * inv * inv_h_.y, u.z * inv * inv_h_.z};
    return true;
  }

  void accept(const Vec3d& q, const Vec3d& kq) {
    p_ = q;
    // The flow at an accepted step's end, checked there for overshoot, is the next step's first
    // stage: kept rather than evaluated again (a fifth of the gradient lookups).
    k1_next_ = kq;
    have_k1_ = true;
    ++end_.steps;
    if (path_ && length(p_ - path_->back()) >= spacing_) path_->push_back(p_);
    // Asked only after a step: a grid point lies on the faces of several cells of a coarser
    // lattice, and whichever one the lookup picked might be on the wrong side of a DE boundary.
    if (known_ && known_->end_from(p_, end_.position)) {
      end_.reached = end_.merged = true;
      done_ = true;
      return;
    }
    if (++run_ >= 4 && step_ < h0_) {  // grow back after a run of accepted steps
      step_ = std::min(2 * step_, h0_);
      run_ = 0;
    }
  }

  // The step failed (a stage without flow) or overshot: halve it; below min_step every step
  // overshoots, and the trajectory is at a critical point.
  void halve(bool overshot) {
    step_ *= 0.5;
    if (overshot) run_ = 0;
    if (step_ < hmin_) return critical_point();
    ++end_.steps;
  }

  // The extremum sought, or a saddle / plateau to be kicked off.
  void critical_point() {
    const Vec3d& p = p_;
    const bool at_edge = !f_.periodic && (p.x <= 0.5 || p.y <= 0.5 || p.z <= 0.5 || p.x >= f_.dims[0] - 1.5 ||
                                          p.y >= f_.dims[1] - 1.5 || p.z >= f_.dims[2] - 1.5);
    if (at_edge || is_sink(g_, p_, direction_)) {
      end_.reached = true;
      if (!at_edge) p_ = refine_critical_point(g_, p_);
      return stop();
    }
    if (end_.kicks >= s_.max_kicks) return stop();
    const std::uint64_t r = splitmix64(kick_seed_ + 0x51ED27ull * std::uint64_t(++end_.kicks));
    const double u = unit_double(r), w = unit_double(splitmix64(r));
    const double z = 2 * u - 1, phi_angle = 6.283185307179586 * w, rr = std::sqrt(std::max(0.0, 1 - z * z));
    p_ = keep(p_ + 0.5 * Vec3d{rr * std::cos(phi_angle), rr * std::sin(phi_angle), z});
    step_ = h0_;
    ++end_.steps;
  }

  void stop() {
    end_.position = p_;
    if (path_ && !(path_->back() == p_)) path_->push_back(p_);
    done_ = true;
  }

  const GradientField& g_;
  const ScalarField& f_;
  const TrajectorySettings& s_;
  int direction_;
  std::uint64_t kick_seed_;
  std::vector<Vec3d>* path_;
  double spacing_;
  const KnownEnds* known_;
  GradientField::Sampler sampler_;
  Vec3d inv_h_;
  double h0_ = 0, hmin_ = 0, step_ = 0;
  int run_ = 0;
  Vec3d p_, k1_next_;
  bool have_k1_ = false, done_ = false;
  TrajectoryEnd end_;
};

TrajectoryEnd follow(Stepper stepper) {
  while (!stepper.done()) stepper.advance();
  return stepper.end();
}

}  // namespace

TrajectoryEnd follow_gradient(const GradientField& g, const Vec3d& start, int direction, const TrajectorySettings& s,
                              std::uint64_t kick_seed, std::vector<Vec3d>* path, double spacing) {
  return follow(Stepper(g, start, direction, s, kick_seed, path, spacing, nullptr));
}

TrajectoryEnd follow_gradient(const GradientField& g, const Vec3d& start, int direction, const TrajectorySettings& s,
                              std::uint64_t kick_seed, const KnownEnds& known) {
  return follow(Stepper(g, start, direction, s, kick_seed, nullptr, 0, &known));
}

}  // namespace de
