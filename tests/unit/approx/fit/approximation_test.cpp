// The paper's approximation on synthetic bundles with known answers: trajectories along a helix
// and an arc whose cross sections are ellipses with known axes and rotation. Also the paper's
// guarantee on the tested levels, the options beyond the paper, and degenerate input.
#include "approx/fit/de_approximation.h"
#include "core/util/quantile.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "approx/fit/approximation_metrics.h"
#include "core/geometry/dee_file.h"
#include "tests/unit/support/temp_dir.h"

namespace de {
namespace {

constexpr double kPi = std::numbers::pi;

// A centre curve with an orthonormal frame along it.
struct Curve {
  std::function<Vec3d(double)> c;  // position at arc parameter s ∈ [0, 1]
  std::function<Vec3d(double)> n;  // unit normal ⊥ tangent
  Vec3d tangent(double s) const { return normalize(c(std::min(s + 1e-6, 1.0)) - c(std::max(s - 1e-6, 0.0))); }
  Vec3d binormal(double s) const { return cross(tangent(s), n(s)); }
};

Curve helix_curve(double R, double pitch, double turns) {
  Curve k;
  k.c = [=](double s) {
    const double a = 2 * kPi * turns * s;
    return Vec3d{R * std::cos(a), R * std::sin(a), pitch * turns * s};
  };
  k.n = [=](double s) {
    const double a = 2 * kPi * turns * s;
    return Vec3d{-std::cos(a), -std::sin(a), 0};  // towards the axis: ⊥ the helix tangent
  };
  return k;
}

Curve arc_curve(double R, double angle) {
  Curve k;
  k.c = [=](double s) { return Vec3d{R * std::cos(angle * s), R * std::sin(angle * s), 0}; };
  k.n = [](double) { return Vec3d{0, 0, 1}; };
  return k;
}

// N trajectories: trajectory j runs along the curve offset by (a cos φ_j, b sin φ_j) in the
// frame turned by ψ(s) = turn·s, φ_j = 2πj/N. Their isopoints at σ average exactly to c(σ), and
// their section covariance is diag(a², b²)/2 in the turned frame: √λ = a/√2, b/√2.
std::vector<Trajectory> bundle(const Curve& k, double a, double b, double turn, int n = 72, int points = 801) {
  std::vector<Trajectory> out(n);
  for (int j = 0; j < n; ++j) {
    const double phi = 2 * kPi * j / n;
    for (int i = 0; i < points; ++i) {
      const double s = double(i) / (points - 1), psi = turn * s;
      const Vec3d u = std::cos(psi) * k.n(s) + std::sin(psi) * k.binormal(s);
      const Vec3d v = -std::sin(psi) * k.n(s) + std::cos(psi) * k.binormal(s);
      out[j].push_back({k.c(s) + a * std::cos(phi) * u + b * std::sin(phi) * v, 10 * s - 3});
    }
  }
  return out;
}

double angle_between_axes(const Vec3d& p, const Vec3d& q) {  // axes have no sign
  return std::acos(std::min(1.0, std::fabs(dot(normalize(p), normalize(q))))) * 180 / kPi;
}

void check_sections(const Curve& k, const ApproximationResult& r, double a, double b, double turn) {
  const auto& samples = r.element.samples;
  ASSERT_GE(samples.size(), 6u);
  // Interior samples: the last one takes the previous segment's tangent, by the paper's rule.
  for (std::size_t i = 1; i + 1 < samples.size(); ++i) {
    const Sample& smp = samples[i];
    const double s = smp.sigma;
    EXPECT_LT(length(smp.c - k.c(s)), 1e-3) << "centre at σ = " << s;  // polyline interpolation error only
    const Vec3d t = sample_tangent(r.element, i);
    const Vec3d want = std::cos(turn * s) * k.n(s) + std::sin(turn * s) * k.binormal(s);
    EXPECT_LT(angle_between_axes(smp.q1, want - dot(want, t) * t), 2.0) << "axis at σ = " << s;
    EXPECT_NEAR(smp.r1, a / std::sqrt(2.0), 0.05 * a / std::sqrt(2.0)) << "σ = " << s;
    EXPECT_NEAR(smp.r2, b / std::sqrt(2.0), 0.05 * b / std::sqrt(2.0)) << "σ = " << s;
  }
}

TEST(Approximation, HelixBundleRecoversCentreAxesAndRadii) {
  const Curve k = helix_curve(10, 12, 1);
  const double a = 2, b = 0.8, turn = kPi / 2;
  ApproximationSettings s;
  s.delta_e = 0.02;
  const ApproximationResult r = approximate_element(bundle(k, a, b, turn), 7, -3, 7, s);
  check_sections(k, r, a, b, turn);
  EXPECT_EQ(r.element.id, 7u);
  EXPECT_EQ(r.element.samples.front().sigma, 0.0);
  EXPECT_EQ(r.element.samples.back().sigma, 1.0);
}

TEST(Approximation, ArcBundleRecoversCentreAxesAndRadii) {
  const Curve k = arc_curve(20, kPi / 2);
  const double a = 3, b = 1, turn = kPi / 3;
  ApproximationSettings s;
  s.delta_e = 0.02;
  check_sections(k, approximate_element(bundle(k, a, b, turn), 1, -3, 7, s), a, b, turn);
}

TEST(Approximation, EveryAcceptedSegmentMeetsTheBound) {
  const Curve k = helix_curve(10, 12, 1.5);
  for (double delta : {0.05, 0.5, 2.0}) {
    ApproximationSettings s;
    s.delta_e = delta;
    const ApproximationResult r = approximate_element(bundle(k, 1.5, 0.6, 1.0, 24), 1, -3, 7, s);
    int accepted = 0;
    for (const LevelCheck& c : r.checks) {
      if (c.split) {
        EXPECT_GT(c.error, delta);
        continue;
      }
      ++accepted;
      EXPECT_LE(c.error, delta) << "segment [" << c.sigma << ", " << c.tau << "]";
    }
    EXPECT_EQ(std::size_t(accepted) + 1, r.element.samples.size());
  }
  // Smaller δ_e, more samples.
  ApproximationSettings coarse, fine;
  coarse.delta_e = 2;
  fine.delta_e = 0.05;
  const auto traj = bundle(k, 1.5, 0.6, 1.0, 24);
  EXPECT_LT(approximate_element(traj, 1, -3, 7, coarse).element.samples.size(),
            approximate_element(traj, 1, -3, 7, fine).element.samples.size());
}

TEST(Approximation, OrientationContinuityKeepsAxesFromFlipping) {
  // An eccentric section turning by 3π/4 along a straight bundle: the eigenvector's sign jumps
  // where its angle passes ±π/2; with the option, consecutive axes never point apart.
  Curve line;
  line.c = [](double s) { return Vec3d{30 * s, 0, 0}; };
  line.n = [](double) { return Vec3d{0, 1, 0}; };
  const auto traj = bundle(line, 2, 0.5, 3 * kPi / 4, 36);
  ApproximationSettings s;
  s.delta_e = 0.001;  // straight: only the initial five levels
  s.min_level_interval = 0.25;
  const auto plain = approximate_element(traj, 1, -3, 7, s).element;
  s.orientation_continuity = true;
  const auto smooth = approximate_element(traj, 1, -3, 7, s).element;
  ASSERT_EQ(plain.samples.size(), smooth.samples.size());
  for (std::size_t i = 1; i < smooth.samples.size(); ++i) EXPECT_GT(dot(smooth.samples[i].q1, smooth.samples[i - 1].q1), 0);
  for (std::size_t i = 0; i < plain.samples.size(); ++i) {
    EXPECT_LT(angle_between_axes(plain.samples[i].q1, smooth.samples[i].q1), 1e-6) << "same ellipses either way";
    EXPECT_DOUBLE_EQ(plain.samples[i].r1, smooth.samples[i].r1);
  }
}

TEST(Approximation, RadiusScaleAndFloor) {
  const Curve k = arc_curve(20, kPi / 2);
  const auto traj = bundle(k, 2, 0.001, 0, 24);
  ApproximationSettings s;
  const auto base = approximate_element(traj, 1, -3, 7, s).element;
  s.radius_scale = 1.5;
  s.min_radius = 0.1;
  const auto scaled = approximate_element(traj, 1, -3, 7, s).element;
  for (std::size_t i = 0; i < base.samples.size(); ++i) {
    EXPECT_NEAR(scaled.samples[i].r1, 1.5 * base.samples[i].r1, 1e-12);
    EXPECT_EQ(scaled.samples[i].r2, 0.1) << "the floor lifts the thin axis";
  }
}

TEST(Approximation, DegenerateInputEndsWithAResultOrAClearError) {
  const Curve k = arc_curve(20, kPi / 2);
  ApproximationSettings s;
  s.delta_e = 0.01;
  auto valid = [](const Element& e) { return check_element(e, AxisCheck::q1_and_q2).empty(); };
  // All trajectories on one line: zero radii, a valid element.
  Trajectory straight;
  for (int i = 0; i <= 100; ++i) straight.push_back({{double(i), 0, 0}, double(i)});
  const auto collinear = approximate_element({straight, straight, straight}, 1, 0, 100, s).element;
  EXPECT_TRUE(valid(collinear));
  for (const Sample& smp : collinear.samples) EXPECT_EQ(smp.r1, 0.0);
  // A single trajectory.
  EXPECT_TRUE(valid(approximate_element({bundle(k, 2, 1, 0, 1)[0]}, 2, -3, 7, s).element));
  // Trajectories that stop at 80% of the scalar range.
  auto short_ones = bundle(k, 2, 1, 0, 12);
  for (Trajectory& t : short_ones) t.resize(t.size() * 8 / 10);
  const auto truncated = approximate_element(short_ones, 3, -3, 7, s).element;
  EXPECT_TRUE(valid(truncated));
  // Beyond the trajectories' reach every level has the same isopoints (their ends): the centre
  // line stops at the first such level instead of repeating a centre.
  EXPECT_GT(truncated.samples.back().sigma, 0.75);
  EXPECT_LE(truncated.samples.back().sigma, 0.8 + 1e-9);
  // Every point twice.
  auto doubled = bundle(k, 2, 1, 0, 12);
  for (Trajectory& t : doubled) {
    Trajectory d;
    for (const auto& p : t) {
      d.push_back(p);
      d.push_back(p);
    }
    t = d;
  }
  const auto dup = approximate_element(doubled, 4, -3, 7, s).element;
  EXPECT_TRUE(valid(dup));
  for (const Sample& smp : dup.samples) EXPECT_TRUE(std::isfinite(smp.r1) && std::isfinite(smp.r2));
  // Nothing to build a centre line from.
  Trajectory point(50, {{1, 2, 3}, 0.0});
  for (std::size_t i = 0; i < point.size(); ++i) point[i].phi = double(i);
  EXPECT_THROW(approximate_element({point}, 5, 0, 49, s), ApproximationError);
  EXPECT_THROW(approximate_element({}, 6, 0, 1, s), ApproximationError);
  EXPECT_THROW(approximate_element({straight}, 7, 5, 5, s), ApproximationError) << "empty scalar range";
  Trajectory nan = straight;
  nan[3].position.x = NAN;
  EXPECT_NO_THROW(approximate_element({straight, nan}, 8, 0, 100, s)) << "a NaN trajectory is left out";
}

TEST(Approximation, StrictModeHoldsTheDenseCentreErrorToTheBound) {
  // The paper's rule tests only midpoints; a wiggle between them escapes it.
  Curve wiggle;
  wiggle.c = [](double s) { return Vec3d{40 * s, 3 * std::sin(8 * kPi * s), 0}; };
  wiggle.n = [](double) { return Vec3d{0, 0, 1}; };
  const auto traj = bundle(wiggle, 1, 0.5, 0, 24, 1601);
  ApproximationSettings s;
  s.delta_e = 0.5;
  const auto paper = approximate_element(traj, 1, -3, 7, s).element;
  s.strict = true;
  const auto strict = approximate_element(traj, 1, -3, 7, s).element;
  const ElementMetrics mp = measure_element(traj, paper), ms = measure_element(traj, strict);
  EXPECT_GT(mp.centre_error_max, 0.5) << "the paper's rule leaves dense levels above δ_e here";
  EXPECT_LE(ms.centre_error_max, 0.5);
  EXPECT_GT(strict.samples.size(), paper.samples.size());
}

TEST(Approximation, MetricsOfAStraightRingBundle) {
  // A straight bundle on a circle of radius a: the fitted radius is a/√2, so every point lies
  // a·(1 − 1/√2) outside the tube; scaled by 1.5 the tube covers them all.
  Curve line;
  line.c = [](double s) { return Vec3d{30 * s, 0, 0}; };
  line.n = [](double) { return Vec3d{0, 1, 0}; };
  const double a = 2;
  const auto traj = bundle(line, a, a, 0, 36);
  ApproximationSettings s;
  const Element plain = approximate_element(traj, 1, -3, 7, s).element;
  const ElementMetrics m = measure_element(traj, plain);
  EXPECT_LT(m.centre_error_max, 1e-9);
  EXPECT_LT(m.coverage, 0.05);
  EXPECT_NEAR(m.surface_distance_p50, a * (1 - 1 / std::sqrt(2.0)), 0.01);
  EXPECT_EQ(m.ellipses, plain.samples.size());
  s.radius_scale = 1.5;
  const Element wide_element = approximate_element(traj, 1, -3, 7, s).element;
  const ElementMetrics wide = measure_element(traj, wide_element);
  EXPECT_GT(wide.coverage, 0.95);
  // Every ring point needs k = √2 to be inside the plain tube.
  std::vector<float> k = m.scale_to_cover;
  EXPECT_NEAR(quantile(k, 0.5), std::sqrt(2.0), 1e-3);
  for (const Sample& smp : wide_element.samples) EXPECT_NEAR(smp.r2, 1.5 * a / std::sqrt(2.0), 1e-6) << "σ = " << smp.sigma;
  EXPECT_NEAR(wide.surface_distance_p50, a * (1.5 / std::sqrt(2.0) - 1), 0.01);
  EXPECT_EQ(approximated_centre(plain, 0.5), plain.samples[2].c);
}

TEST(Approximation, ResultsWriteAsDeeFiles) {
  TempDir dir;
  const auto traj = bundle(helix_curve(10, 12, 1), 2, 0.8, 1.0, 24);
  DataSet d;
  for (std::uint64_t id : {3u, 9u}) d.elements.push_back(approximate_element(traj, id, -3, 7, {}).element);
  write_dee(dir.file("a.dee"), d);
  EXPECT_EQ(read_dee(dir.file("a.dee")).elements.size(), 2u);
}

}  // namespace
}  // namespace de
