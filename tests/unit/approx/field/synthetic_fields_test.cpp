// Synthetic fields: the GRF's normalisation, determinism, Taylor scale and density of maxima
// (Bardeen et al. 1986), and the cosine field's exact samples.
#include "approx/field/synthetic_fields.h"
#include "approx/field/field_statistics.h"

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <numbers>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr double kPi = std::numbers::pi;

// Grid points above all 26 neighbours (periodic).
int count_maxima(const ScalarField& f) {
  const int nx = f.dims[0], ny = f.dims[1], nz = f.dims[2];
  int count = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double v = f.at(i, j, k);
        bool top = true;
        for (int dz = -1; dz <= 1 && top; ++dz)
          for (int dy = -1; dy <= 1 && top; ++dy)
            for (int dx = -1; dx <= 1 && top; ++dx)
              if ((dx || dy || dz) && f.at((i + dx + nx) % nx, (j + dy + ny) % ny, (k + dz + nz) % nz) >= v) top = false;
        count += top;
      }
  return count;
}

// Bardeen, Bond, Kaiser & Szalay (1986), eq. 4.11: peaks of a 3-D Gaussian field have the
// density (29 − 6√6) / (8π² 5^{3/2}) R*⁻³ ≈ 0.0162 R*⁻³ with R* = √3 σ1/σ2, σj² = Σ k^{2j} P(k),
// here summed over exactly the grid's modes with the generator's spectrum.
double expected_maxima(const GrfParameters& p) {
  const int n = p.n;
  double s1 = 0, s2 = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        const int ka = a <= n / 2 ? a : a - n, kb = b <= n / 2 ? b : b - n, kc = c <= n / 2 ? c : c - n;
        const double k = 2 * kPi / n * std::sqrt(double(ka * ka + kb * kb + kc * kc));
        if (k == 0) continue;
        const double power = grf_spectrum(k, p.k0, p.eta) / (k * k);
        s1 += k * k * power;
        s2 += k * k * k * k * power;
      }
  const double r_star = std::sqrt(3.0) * std::sqrt(s1 / s2);
  const double density = (29 - 6 * std::sqrt(6.0)) / (8 * kPi * kPi * std::pow(5.0, 1.5));
  return density / (r_star * r_star * r_star) * double(n) * n * n;
}

TEST(GaussianRandomField, ZeroMeanUnitVarianceAndDeterministic) {
  const GrfParameters p{32, 0.2, 1.5, test_seed()};
  const ScalarField f = gaussian_random_field(p);
  double mean = 0, var = 0;
  for (double v : f.values) mean += v;
  mean /= double(f.size());
  for (double v : f.values) var += (v - mean) * (v - mean);
  EXPECT_NEAR(mean, 0, 1e-12);
  EXPECT_NEAR(var / double(f.size()), 1, 1e-12);
  EXPECT_EQ(gaussian_random_field(p).values, f.values);
  GrfParameters q = p;
  q.seed += 1;
  EXPECT_NE(gaussian_random_field(q).values, f.values);
  EXPECT_TRUE(f.periodic);
  EXPECT_EQ(f.spacing, (Vec3d{1, 1, 1}));
}

TEST(GaussianRandomField, DefaultsGiveATaylorScaleOfAboutTenCells) {
  // One realisation's λ scatters: over seeds 1..150 (de-synth grf --n 128) the mean is 10.46
  // cells, the standard deviation 0.34, the range 9.61 to 11.51. The band is mean ± 4σ.
  GrfParameters p;
  p.seed = test_seed();
  const double lambda = taylor_scale_cells(gaussian_random_field(p));
  RecordProperty("taylor_scale_cells", std::to_string(lambda));
  EXPECT_GT(lambda, 9.1);
  EXPECT_LT(lambda, 11.8);
}

TEST(GaussianRandomField, MaximaDensityMatchesBardeen) {
  // 48 fresh 128³ realisations with the default spectrum (about 100 maxima each): the mean count
  // has a relative spread near 1%, so 5% is a real bound and no flake.
  GrfParameters p;
  const double expected = expected_maxima(p);
  constexpr int kRealisations = 48;
  std::atomic<long> total{0};
  const std::uint64_t base = test_seed();
  tbb::parallel_for(0, kRealisations, [&](int r) {
    GrfParameters q = p;
    q.seed = base + std::uint64_t(r) * 7919;
    total += count_maxima(gaussian_random_field(q));
  });
  const double mean = double(total.load()) / kRealisations;
  RecordProperty("maxima_per_field", std::to_string(mean));
  RecordProperty("expected_per_field", std::to_string(expected));
  EXPECT_NEAR(mean / expected, 1.0, 0.05) << mean << " maxima per field, Bardeen et al. expect " << expected;
}

TEST(GaussianRandomField, RejectsBadParameters) {
  EXPECT_THROW(gaussian_random_field({2, 0.1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(gaussian_random_field({16, -1, 1, 1}), std::invalid_argument);
  EXPECT_THROW(gaussian_random_field({16, 0.1, NAN, 1}), std::invalid_argument);
}

TEST(CosineField, SamplesCellCentresAndScalesTheBox) {
  const ScalarField f = cosine_field(16, 1, 2, 3, {1, 2, 0.5});
  const double h = 2 * kPi / 16;
  EXPECT_DOUBLE_EQ(f.at(0, 0, 0), std::cos(h / 2) + 2 * std::cos(h / 2) + 3 * std::cos(h / 2));
  EXPECT_DOUBLE_EQ(f.at(5, 9, 2), std::cos(5.5 * h) + 2 * std::cos(9.5 * h) + 3 * std::cos(2.5 * h));
  EXPECT_DOUBLE_EQ(f.spacing.y, 2 * h);
  EXPECT_DOUBLE_EQ(f.spacing.z, 0.5 * h);
}

TEST(TaylorScale, DoesNotDependOnTheFieldsScaleUpToTheLargestValueTaken) {
  // Squares of values near 1e150 overflowed: the Taylor scale came out NaN.
  ScalarField f = cosine_field(16);
  const double lambda = taylor_scale_cells(f);
  for (double& v : f.values) v *= 9e149 / 3;
  EXPECT_NEAR(taylor_scale_cells(f), lambda, 1e-12 * lambda);
  for (double& v : f.values) v = 4;
  EXPECT_TRUE(std::isnan(taylor_scale_cells(f))) << "a constant field has no Taylor scale";
}

}  // namespace
}  // namespace de
