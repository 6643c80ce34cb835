// The approximation metrics' shortcuts against the plain definitions, on fresh random bundles:
// the dense isopoint centre in one pass along each trajectory, and the tube measured with its
// tubelets passed by wherever bounds allow (approx/fit/approximation_metrics.h). Both must give
// the plain definitions' numbers bit for bit, on bent, thin, flat and jagged tubes.
#include "approx/fit/approximation_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "approx/fit/de_approximation.h"
#include "core/util/quantile.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr double kPi = std::numbers::pi;

// A bundle of `n` trajectories around a random bent centre line (a helix of random radius,
// pitch and turns), with radii that swell and shrink by up to `swell` times and sections as flat
// as `flatness`, points jittered by `jitter` cells; φ rises along each trajectory, with noise
// that makes it fall back now and then when `jagged`.
std::vector<Trajectory> random_bundle(std::mt19937_64& rng, int n, double swell, double flatness, double jitter, bool jagged) {
  std::uniform_real_distribution<double> u(0, 1);
  const double R = 2 + 20 * u(rng), pitch = 1 + 30 * u(rng), turns = 0.1 + 1.2 * u(rng);
  const double a = 0.5 + 4 * u(rng), b = a * flatness, phase = 2 * kPi * u(rng);
  const Vec3d origin{200 * u(rng), 200 * u(rng), 200 * u(rng)};
  const int points = 60 + int(300 * u(rng));
  std::normal_distribution<double> noise(0, 1);
  std::vector<Trajectory> out(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const double angle = 2 * kPi * u(rng), spread = std::sqrt(u(rng)) * 1.6;
    for (int i = 0; i < points; ++i) {
      const double s = double(i) / (points - 1), t = 2 * kPi * turns * s;
      const Vec3d c{R * std::cos(t), R * std::sin(t), pitch * turns * s};
      const Vec3d normal{-std::cos(t), -std::sin(t), 0};
      const Vec3d tangent = normalize(Vec3d{-R * std::sin(t), R * std::cos(t), pitch / (2 * kPi)});
      const Vec3d binormal = cross(tangent, normal);
      const double scale = 1 + (swell - 1) * 0.5 * (1 + std::sin(5 * kPi * s + phase));
      const Vec3d offset = spread * scale * (a * std::cos(angle) * normal + b * std::sin(angle) * binormal);
      const Vec3d wobble = jitter * Vec3d{noise(rng), noise(rng), noise(rng)};
      const double phi = 10 * s - 3 + (jagged ? 0.08 * noise(rng) : 0);
      out[std::size_t(j)].push_back({origin + c + offset + wobble, phi});
    }
  }
  return out;
}

// The plain definitions: every tubelet tested for every point.
ElementMetrics every_tubelet(const std::vector<Trajectory>& trajectories, const Element& e, const TubeletSettings& tubes) {
  ElementMetrics m;
  m.ellipses = e.samples.size();
  for (int l = 0; l < kDenseLevels; ++l) {
    const double sigma = double(l) / (kDenseLevels - 1);
    const double d = length(isopoint_centre(trajectories, e.phi_min, e.phi_max, sigma) - approximated_centre(e, sigma));
    m.centre_error_max = std::max(m.centre_error_max, d);
    m.centre_error_mean += d / kDenseLevels;
  }
  std::vector<Tubelet> tube;
  append_tubelets(e, 0, tubes, tube);
  std::vector<double> distances;
  std::size_t inside = 0;
  for (const Trajectory& t : trajectories) {
    for (const TrajectoryPoint& p : t) {
      bool in = false;
      double d = std::numeric_limits<double>::infinity(), k = d;
      for (const Tubelet& tb : tube) {
        in = in || tubelet_contains(tb, p.position);
        d = std::min(d, surface_distance(tb, p.position));
        k = std::min(k, scale_to_contain(tb, p.position));
      }
      inside += in;
      distances.push_back(d);
      m.scale_to_cover.push_back(float(k));
    }
  }
  m.points = distances.size();
  m.coverage = m.points ? double(inside) / double(m.points) : 0;
  m.surface_distance_p50 = quantile(distances, 0.50);
  m.surface_distance_p95 = quantile(distances, 0.95);
  return m;
}

void expect_same_metrics(const ElementMetrics& fast, const ElementMetrics& plain, const std::string& what) {
  EXPECT_EQ(fast.centre_error_max, plain.centre_error_max) << what;
  EXPECT_EQ(fast.centre_error_mean, plain.centre_error_mean) << what;
  EXPECT_EQ(fast.coverage, plain.coverage) << what;
  EXPECT_EQ(fast.surface_distance_p50, plain.surface_distance_p50) << what;
  EXPECT_EQ(fast.surface_distance_p95, plain.surface_distance_p95) << what;
  EXPECT_EQ(fast.points, plain.points) << what;
  EXPECT_EQ(fast.ellipses, plain.ellipses) << what;
  ASSERT_EQ(fast.scale_to_cover.size(), plain.scale_to_cover.size()) << what;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < fast.scale_to_cover.size(); ++i) differ += fast.scale_to_cover[i] != plain.scale_to_cover[i];
  EXPECT_EQ(differ, 0u) << what << ": radius scales that differ";
}

TEST(IsopointCentres, EqualIsopointCentreAtEveryLevel) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Trajectory> t = random_bundle(rng, 8, 2, 0.5, 0.1, trial % 2 == 0);
    // The cases the one pass must get right: a plateau of equal φ, a trajectory that starts
    // above σ = 0 and ends below σ = 1, a single point, an empty one, a non-finite φ.
    for (std::size_t i = 10; i < 30; ++i) t[0][i].phi = t[0][10].phi;
    for (TrajectoryPoint& p : t[1]) p.phi = 0.5 * p.phi + 1;
    t[2].resize(1);
    t[3].clear();
    t[4][7].phi = std::numeric_limits<double>::quiet_NaN();
    const double lo = -3 + 0.5 * u(rng), hi = 7 - 0.5 * u(rng);
    const std::vector<Vec3d> one_pass = isopoint_centres(t, lo, hi, kDenseLevels);
    ASSERT_EQ(one_pass.size(), std::size_t(kDenseLevels));
    int differ = 0;
    for (int l = 0; l < kDenseLevels; ++l) {
      const Vec3d each = isopoint_centre(t, lo, hi, double(l) / (kDenseLevels - 1));
      differ += !(each.x == one_pass[l].x && each.y == one_pass[l].y && each.z == one_pass[l].z);
    }
    EXPECT_EQ(differ, 0) << "trial " << trial;
  }
  EXPECT_THROW(isopoint_centres({}, 0, 1, 1), std::invalid_argument);
}

TEST(ApproximationMetrics, PassingTubeletsByChangesNoResult) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  TubeletSettings miter, round;
  round.joints = JointMode::round;
  const TubeletSettings settings[] = {unshortened_tubes(), miter, round};
  const char* names[] = {"unshortened gap", "miter", "round"};
  for (int trial = 0; trial < 24; ++trial) {
    // Up to 6× swelling (subdivided tubelets), sections up to 50:1, jagged φ.
    const double swell = 1 + 5 * u(rng), flatness = trial % 3 == 0 ? 0.02 : 0.2 + 0.8 * u(rng);
    std::vector<Trajectory> t = random_bundle(rng, 6 + int(20 * u(rng)), swell, flatness, 0.3 * u(rng), trial % 2 == 1);
    // Stray points: far away, on the centre line's ends.
    t[0][3].position = t[0][3].position + Vec3d{1e4, -3e3, 50};
    t[1].front().position = t[1].front().position * 1.5;
    ApproximationSettings a;
    a.sections = trial % 4 == 0 ? SectionRadii::calibrated : SectionRadii::paper;
    a.delta_e = 0.3 + 3 * u(rng);
    const Element e = approximate_element(t, 1, -3, 7, a).element;
    for (int s = 0; s < 3; ++s) {
      const std::string what = "trial " + std::to_string(trial) + ", " + names[s] + " joints";
      expect_same_metrics(measure_element(t, e, settings[s]), every_tubelet(t, e, settings[s]), what);
    }
  }
}

TEST(ApproximationMetrics, DenseCentreIsSharedAcrossApproximations) {
  std::mt19937_64 rng(test_seed());
  const std::vector<Trajectory> t = random_bundle(rng, 12, 3, 0.4, 0.2, true);
  ApproximationSettings a;
  a.delta_e = 0.5;
  const Element fine = approximate_element(t, 1, -3, 7, a).element;
  a.delta_e = 4;
  const Element coarse = approximate_element(t, 1, -3, 7, a).element;
  const std::vector<Vec3d> centre = dense_centre(t, fine);
  expect_same_metrics(measure_element(t, coarse, centre), every_tubelet(t, coarse, unshortened_tubes()), "coarse");
  // The finer tolerance strays no farther; where the bundle is straight enough for the coarser
  // one's samples to meet it too (some seeds), both stray alike.
  EXPECT_LE(measure_element(t, fine, centre).centre_error_max, measure_element(t, coarse, centre).centre_error_max);
  EXPECT_GE(fine.samples.size(), coarse.samples.size());
}

}  // namespace
}  // namespace de
