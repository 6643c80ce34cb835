#include "approx/fit/de_approximation.h"

#include "approx/fit/approximation_metrics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>

namespace de {

namespace {

// The point where one trajectory crosses level σ (linear interpolation between its points);
// its end points stand for levels beyond its range.
Vec3d isopoint(const Trajectory& t, double phi_min, double range, double sigma) {
  auto level = [&](const TrajectoryPoint& p) { return (p.phi - phi_min) / range; };
  if (sigma <= level(t.front())) return t.front().position;
  if (sigma >= level(t.back())) return t.back().position;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const double a = level(t[i]), b = level(t[i + 1]);
    if ((a - sigma) * (b - sigma) <= 0 && a != b) {
      const double w = (sigma - a) / (b - a);
      return t[i].position + w * (t[i + 1].position - t[i].position);
    }
  }
  return t.back().position;  // not monotone and never crossing: cannot happen after the tests above
}

// The trajectory's crossing of the plane through c with normal n closest to c, if any.
bool closest_crossing(const Trajectory& t, const Vec3d& c, const Vec3d& n, Vec3d& out) {
  double best = std::numeric_limits<double>::infinity();
  // Points within rounding of the plane are on it (trajectories start and end exactly on the
  // planes at σ = 0 and 1, which a 1e-17 tilt would otherwise make them miss).
  const double tol = 1e-9 * (1 + length(c));
  auto side = [&](const Vec3d& p) {
    const double d = dot(p - c, n);
    return std::fabs(d) <= tol ? 0.0 : d;
  };
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const Vec3d a = t[i].position, b = t[i + 1].position;
    const double da = side(a), db = side(b);
    if (da * db > 0) continue;
    const Vec3d x = da == db ? a : a + (da / (da - db)) * (b - a);
    const double d = length(x - c);
    if (d < best) {
      best = d;
      out = x;
    }
  }
  return best < std::numeric_limits<double>::infinity();
}

// One cross section: the plane's frame (t its normal, n and b in it), the isopoints in (n, b)
// about the sample centre, and their covariance.
struct SectionCut {
  Vec3d t, n, b;
  SectionPoints points;
  SectionCovariance cov;
};

SectionCut cut_section(const std::vector<Trajectory>& trajectories, const Element& e, std::size_t k) {
  SectionCut cut;
  const Vec3d& centre = e.samples[k].c;
  cut.t = sample_tangent(e, k);
  cut.n = any_perpendicular(cut.t);
  cut.b = cross(cut.t, cut.n);
  for (const Trajectory& tr : trajectories) {
    Vec3d x;
    if (closest_crossing(tr, centre, cut.t, x)) cut.points.push_back({dot(x - centre, cut.n), dot(x - centre, cut.b)});
  }
  cut.cov = section_covariance(cut.points);
  return cut;
}

// The radii of every section: the paper's k·√λ, or calibrated to hold a share q of each
// section's isopoints with the scale smoothed along the element; the floor applies to both.
void set_radii(const std::vector<SectionCut>& cuts, const ApproximationSettings& s, std::vector<Sample>& samples) {
  const double floor = s.min_radius * s.cell;
  if (s.sections == SectionRadii::paper) {
    for (std::size_t k = 0; k < cuts.size(); ++k) {
      samples[k].r1 = std::max(s.radius_scale * std::sqrt(cuts[k].cov.l1), floor);
      samples[k].r2 = std::max(s.radius_scale * std::sqrt(cuts[k].cov.l2), floor);
    }
    return;
  }
  std::vector<EllipseShape> shapes;
  std::vector<std::optional<double>> scales;
  for (const SectionCut& cut : cuts) {
    shapes.push_back(calibration_shape(cut.points, cut.cov));
    scales.push_back(coverage_scale(cut.points, cut.cov.theta, shapes.back(), s.section_coverage));
  }
  const std::vector<double> smoothed = smooth_scales(scales);
  for (std::size_t k = 0; k < cuts.size(); ++k) {
    const double scale = s.radius_scale * smoothed[k], paper_r1 = s.radius_scale * std::sqrt(cuts[k].cov.l1);
    samples[k].r1 = std::max(calibrated_radius(scale, shapes[k].rho1, paper_r1), floor);
    samples[k].r2 = std::max(calibrated_radius(scale, shapes[k].rho2, paper_r1), floor);
  }
}

// The same ellipse as ±q1 (and, when nearly circular, as ±q2 with the radii swapped): keep the
// representative closest to the previous sample's first axis.
void keep_axes_turning_least(const Sample& prev, const Vec3d& t, Sample& smp) {
  Vec3d ref = prev.q1 - dot(prev.q1, t) * t;
  if (length(ref) <= 1e-6) return;
  ref = normalize(ref);
  if (std::fabs(smp.r1 - smp.r2) <= 0.1 * smp.r1 && std::fabs(dot(smp.q2, ref)) > std::fabs(dot(smp.q1, ref))) {
    std::swap(smp.r1, smp.r2);
    smp.q1 = smp.q2;
  }
  if (dot(smp.q1, ref) < 0) smp.q1 = -smp.q1;
  smp.q2 = cross(t, smp.q1);
}

}  // namespace

Vec3d isopoint_centre(const std::vector<Trajectory>& trajectories, double phi_min, double phi_max, double sigma) {
  const double range = phi_max - phi_min;
  Vec3d sum{0, 0, 0};
  std::size_t n = 0;
  for (const Trajectory& t : trajectories) {
    if (t.empty()) continue;
    sum += isopoint(t, phi_min, range, sigma);
    ++n;
  }
  return sum / double(n);
}

std::vector<Vec3d> isopoint_centres(const std::vector<Trajectory>& trajectories, double phi_min, double phi_max, int levels) {
  if (levels < 2) throw std::invalid_argument("isopoint_centres needs at least 2 levels");
  const double range = phi_max - phi_min;
  const auto sigma = [&](int l) { return double(l) / (levels - 1); };
  std::vector<Vec3d> sum(std::size_t(levels), Vec3d{0, 0, 0});
  std::size_t n = 0;
  std::vector<double> level;
  std::vector<std::ptrdiff_t> crossing(static_cast<std::size_t>(levels));  // isopoint's first crossing segment
  for (const Trajectory& t : trajectories) {
    if (t.empty()) continue;
    ++n;
    level.resize(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) level[i] = (t[i].phi - phi_min) / range;
    // Each segment, in order, claims the levels it crosses that no earlier one has: a segment
    // visits only the levels of its own span (one more each side for rounding), and the test is
    // isopoint's own.
    std::fill(crossing.begin(), crossing.end(), -1);
    for (std::size_t i = 0; i + 1 < t.size(); ++i) {
      const double a = level[i], b = level[i + 1];
      if (!(a != b && std::isfinite(a) && std::isfinite(b))) continue;
      const double lo = std::clamp(std::min(a, b), -1.0, 2.0) * (levels - 1),
                   hi = std::clamp(std::max(a, b), -1.0, 2.0) * (levels - 1);
      const int first = std::max(0, int(std::ceil(lo)) - 1), last = std::min(levels - 1, int(std::floor(hi)) + 1);
      for (int l = first; l <= last; ++l)
        if (crossing[l] < 0 && (a - sigma(l)) * (b - sigma(l)) <= 0) crossing[l] = std::ptrdiff_t(i);
    }
    for (int l = 0; l < levels; ++l) {
      const double x = sigma(l);
      if (x <= level.front()) {
        sum[l] += t.front().position;
      } else if (x >= level.back() || crossing[l] < 0) {
        sum[l] += t.back().position;
      } else {
        const std::size_t i = std::size_t(crossing[l]);
        const double w = (x - level[i]) / (level[i + 1] - level[i]);
        sum[l] += t[i].position + w * (t[i + 1].position - t[i].position);
      }
    }
  }
  for (Vec3d& c : sum) c = c / double(n);
  return sum;
}

ApproximationResult approximate_element(const std::vector<Trajectory>& trajectories, std::uint64_t id, double phi_min,
                                        double phi_max, const ApproximationSettings& s) {
  const std::string who = "element id " + std::to_string(id) + ": ";
  std::vector<Trajectory> usable;
  for (const Trajectory& t : trajectories) {
    bool finite = !t.empty();
    for (const TrajectoryPoint& p : t) finite = finite && isfinite(p.position) && std::isfinite(p.phi);
    if (finite) usable.push_back(t);
  }
  if (usable.empty()) throw ApproximationError(who + "no usable trajectories");
  if (!(std::isfinite(phi_min) && std::isfinite(phi_max) && phi_max > phi_min))
    throw ApproximationError(who + "scalar range [" + std::to_string(phi_min) + ", " + std::to_string(phi_max) + "] is empty");
  if (!(s.delta_e > 0) || !(s.cell > 0) || !(s.min_level_interval > 0))
    throw ApproximationError("delta_e, cell and the level floor must be > 0");
  if (s.sections == SectionRadii::calibrated && !(s.section_coverage > 0 && s.section_coverage <= 1))
    throw ApproximationError("the section coverage must be in (0, 1], not " + std::to_string(s.section_coverage));

  // Step 1: centre line, depth-first refinement from σ ∈ {0, .25, .5, .75, 1} (paper §3.2).
  ApproximationResult result;
  std::map<double, Vec3d> centre;
  auto c = [&](double sigma) {
    auto it = centre.find(sigma);
    if (it == centre.end()) it = centre.emplace(sigma, isopoint_centre(usable, phi_min, phi_max, sigma)).first;
    return it->second;
  };
  const double bound = s.delta_e * s.cell;
  std::vector<double> levels = {0.0};
  auto refine = [&](auto&& self, double sigma, double tau) -> void {
    const double mu = 0.5 * (sigma + tau);
    const double err = length(c(mu) - 0.5 * (c(sigma) + c(tau)));
    bool split = err > bound && 0.5 * (tau - sigma) >= s.min_level_interval;
    if (s.strict && !split && 0.5 * (tau - sigma) >= s.min_level_interval) {
      // The paper's rule tests only the midpoint; strict mode tests every dense level inside.
      for (int l = int(std::ceil(sigma * (kDenseLevels - 1))); l <= int(std::floor(tau * (kDenseLevels - 1))) && !split; ++l) {
        const double x = double(l) / (kDenseLevels - 1);
        if (x <= sigma || x >= tau) continue;
        const double w = (x - sigma) / (tau - sigma);
        split = length(c(x) - ((1 - w) * c(sigma) + w * c(tau))) > bound;
      }
    }
    result.checks.push_back({sigma, tau, mu, err, split});
    if (split) {
      self(self, sigma, mu);
      self(self, mu, tau);
    } else {
      levels.push_back(tau);
    }
  };
  const double start[] = {0.0, 0.25, 0.5, 0.75, 1.0};
  for (int i = 0; i + 1 < 5; ++i) refine(refine, start[i], start[i + 1]);

  // Consecutive samples must have distinct centres (the tangent between them is the plane normal).
  std::vector<double> kept;
  for (double l : levels) {
    if (!kept.empty() && length(c(l) - c(kept.back())) <= 1e-9 * (1 + length(c(l)))) continue;
    kept.push_back(l);
  }
  if (kept.size() < 2) throw ApproximationError(who + "all isopoint centres coincide: no centre line");

  // Step 2: cross sections ⊥ the centre line (paper §3.3).
  Element& e = result.element;
  e.id = id;
  e.phi_min = phi_min;
  e.phi_max = phi_max;
  e.samples.resize(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) e.samples[k].c = c(kept[k]);
  std::vector<SectionCut> cuts;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    e.samples[k].sigma = kept[k];
    cuts.push_back(cut_section(usable, e, k));
  }
  set_radii(cuts, s, e.samples);
  for (std::size_t k = 0; k < kept.size(); ++k) {
    Sample& smp = e.samples[k];
    const SectionCut& cut = cuts[k];
    smp.q1 = std::cos(cut.cov.theta) * cut.n + std::sin(cut.cov.theta) * cut.b;
    smp.q2 = cross(cut.t, smp.q1);
    if (s.orientation_continuity && k > 0) keep_axes_turning_least(e.samples[k - 1], cut.t, smp);
  }
  if (std::string bad = check_element(e, AxisCheck::q1_and_q2); !bad.empty()) throw ApproximationError(who + bad);
  return result;
}

}  // namespace de
