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
    // A rank holds the gradient one plane beyond the trajectories it owns (slab_decomposition.h):
    // Newton may wander up to 0.9 cells off and come back (what lands beyond 0.1 is dropped
    // below). Stopping it at 0.1 instead changed 0.04% of the labels of a 128³ field.
    if (!isfinite(step) || length(step) > 0.5 || length(p + step - start) > 0.9) break;
    p += step;
    if (length(step) < 1e-10) break;
  }
  // Keep the refinement only if it stayed by the stepping's end point and made ∇φ smaller.
  if (length(p - start) > 0.1 || !(length(g.gradient(p)) <= length(g.gradient(start)))) return start;
  return p;
}

}  // namespace

bool is_sink(const GradientField& g, const Vec3d& p, int direction) {
  const GridShape& f = g.field();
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

TrajectoryState start_trajectory(const GridShape& f, const Vec3d& start, int direction, const TrajectorySettings& s,
                                 std::uint64_t kick_seed) {
  TrajectoryState t;
  t.p = start;
  t.step = s.step * std::min({f.spacing.x, f.spacing.y, f.spacing.z});
  t.kick_seed = kick_seed;
  t.direction = std::int8_t(direction);
  return t;
}

int plane_of(const GridShape& f, double z) {
  int lo, hi;
  double t;
  gradient_field_locate_axis(z, f.dims[2], f.periodic, lo, hi, t);
  return lo;
}

bool OwnedPlanes::hold(const GridShape& f, double z) const {
  const int k = plane_of(f, z);
  return k >= first && k < end;
}

namespace {

// One trajectory, a step at a time: advance() takes one RK4 step (accepted or halved) or deals
// with a critical point, until done(). Its state is a TrajectoryState, so that a step can be
// the first on another rank.
class Stepper {
 public:
  Stepper(const GradientField& g, const TrajectorySettings& s, const TrajectoryState& state, std::vector<Vec3d>* path,
          double spacing, const KnownEnds* known)
      : g_(g), f_(g.field()), s_(s), path_(path), spacing_(spacing), known_(known), sampler_(g), t_(state) {
    const double cell = std::min({f_.spacing.x, f_.spacing.y, f_.spacing.z});
    inv_h_ = {1 / f_.spacing.x, 1 / f_.spacing.y, 1 / f_.spacing.z};
    h0_ = s.step * cell;
    hmin_ = s.min_step * cell;
    if (path_ && path_->empty()) path_->push_back(t_.p);
  }

  bool done() const { return done_; }
  const TrajectoryEnd& end() const { return end_; }
  const TrajectoryState& state() const { return t_; }

  // Asks KnownEnds about the last accepted step's end, where that was left for the next step
  // (on whichever rank takes it). Asked only after a step: a grid point lies on the faces of
  // several cells of a coarser lattice, and whichever one the lookup picked might be on the
  // wrong side of a DE boundary.
  void check_known() {
    if (!t_.check_known) return;
    t_.check_known = false;
    if (known_->end_from(t_.p, end_.position)) {
      end_.reached = end_.merged = true;
      done_ = true;
    }
  }

  void advance() {
    if (t_.steps >= s_.max_steps) return stop();
    Vec3d k1, k2, k3, k4;
    const bool moving = t_.have_k1 ? (k1 = t_.k1_next, true) : velocity(t_.p, k1);
    t_.have_k1 = false;
    if (!moving) return critical_point();  // exactly critical (or a plateau)
    const double h = t_.step;
    if (!velocity(t_.p + (0.5 * h) * k1, k2) || !velocity(t_.p + (0.5 * h) * k2, k3) || !velocity(t_.p + h * k3, k4))
      return halve(false);
    // Accept the step unless it overshoots: where the flow at its end (or at an RK4 stage)
    // points backwards, the extremum lies inside it. (The gradient field's zero, not the
    // trilinear φ's highest corner, is the extremum: the two differ by up to half a cell.)
    const Vec3d q = keep(t_.p + (h / 6) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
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
    const double d = t_.direction;
    Vec3d u{d * grad.x, d * grad.y, d * grad.z};  // physical direction of travel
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
    t_.p = q;
    // The flow at an accepted step's end, checked there for overshoot, is the next step's first
    // stage: kept rather than evaluated again (a fifth of the gradient lookups).
    t_.k1_next = kq;
    t_.have_k1 = true;
    ++t_.steps;
    if (path_ && length(t_.p - path_->back()) >= spacing_) path_->push_back(t_.p);
    if (++t_.run >= 4 && t_.step < h0_) {  // grow back after a run of accepted steps
      t_.step = std::min(2 * t_.step, h0_);
      t_.run = 0;
    }
    t_.check_known = known_ != nullptr;
  }

  // The step failed (a stage without flow) or overshot: halve it; below min_step every step
  // overshoots, and the trajectory is at a critical point.
  void halve(bool overshot) {
    t_.step *= 0.5;
    if (overshot) t_.run = 0;
    if (t_.step < hmin_) return critical_point();
    ++t_.steps;
  }

  // The extremum sought, or a saddle / plateau to be kicked off.
  void critical_point() {
    const Vec3d& p = t_.p;
    const bool at_edge = !f_.periodic && (p.x <= 0.5 || p.y <= 0.5 || p.z <= 0.5 || p.x >= f_.dims[0] - 1.5 ||
                                          p.y >= f_.dims[1] - 1.5 || p.z >= f_.dims[2] - 1.5);
    if (at_edge || is_sink(g_, t_.p, t_.direction)) {
      end_.reached = true;
      if (!at_edge) t_.p = refine_critical_point(g_, t_.p);
      return stop();
    }
    if (t_.kicks >= s_.max_kicks) return stop();
    const std::uint64_t r = splitmix64(t_.kick_seed + 0x51ED27ull * std::uint64_t(++t_.kicks));
    const double u = unit_double(r), w = unit_double(splitmix64(r));
    const double z = 2 * u - 1, phi_angle = 6.283185307179586 * w, rr = std::sqrt(std::max(0.0, 1 - z * z));
    t_.p = keep(t_.p + 0.5 * Vec3d{rr * std::cos(phi_angle), rr * std::sin(phi_angle), z});
    t_.step = h0_;
    ++t_.steps;
  }

  void stop() {
    end_.position = t_.p;
    if (path_ && !(path_->back() == t_.p)) path_->push_back(t_.p);
    done_ = true;
  }

  const GradientField& g_;
  const GridShape& f_;
  const TrajectorySettings& s_;
  std::vector<Vec3d>* path_;
  double spacing_;
  const KnownEnds* known_;
  GradientField::Sampler sampler_;
  Vec3d inv_h_;
  double h0_ = 0, hmin_ = 0;
  TrajectoryState t_;
  bool done_ = false;
  TrajectoryEnd end_;
};

// Steps while `owned` holds the position; true when the trajectory has ended.
bool run(Stepper& stepper, const GridShape& f, const OwnedPlanes* owned) {
  for (;;) {
    if (owned && !owned->hold(f, stepper.state().p.z)) return false;
    stepper.check_known();
    if (stepper.done()) return true;
    stepper.advance();
    if (stepper.done()) return true;
  }
}

TrajectoryEnd finished(const Stepper& stepper) {
  TrajectoryEnd end = stepper.end();
  end.steps = stepper.state().steps;
  end.kicks = stepper.state().kicks;
  return end;
}

}  // namespace

bool continue_trajectory(const GradientField& g, const TrajectorySettings& s, const KnownEnds* known, const OwnedPlanes& owned,
                         TrajectoryState& state, TrajectoryEnd& end, std::vector<Vec3d>* path, double spacing) {
  Stepper stepper(g, s, state, path, spacing, known);
  const bool ended = run(stepper, g.field(), &owned);
  if (ended) end = finished(stepper);
  else state = stepper.state();
  return ended;
}

TrajectoryEnd follow_gradient(const GradientField& g, const Vec3d& start, int direction, const TrajectorySettings& s,
                              std::uint64_t kick_seed, std::vector<Vec3d>* path, double spacing) {
  Stepper stepper(g, s, start_trajectory(g.field(), start, direction, s, kick_seed), path, spacing, nullptr);
  run(stepper, g.field(), nullptr);
  return finished(stepper);
}

TrajectoryEnd follow_gradient(const GradientField& g, const Vec3d& start, int direction, const TrajectorySettings& s,
                              std::uint64_t kick_seed, const KnownEnds& known) {
  Stepper stepper(g, s, start_trajectory(g.field(), start, direction, s, kick_seed), nullptr, 0, &known);
  run(stepper, g.field(), nullptr);
  return finished(stepper);
}

}  // namespace de
