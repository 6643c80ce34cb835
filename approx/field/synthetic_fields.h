// Synthetic scalar fields that stand in for DNS data (ARCHITECTURE.md, "Data").
//
// Units: lengths are in grid cells (spacing 1), wavenumbers in radians per cell (a wave of
// wavelength ℓ cells has k = 2π/ℓ; the grid resolves k up to π).
#pragma once

#include <cstdint>

#include "approx/field/scalar_field.h"

namespace de {

struct GrfParameters {
  int n = 128;      // grid points per side (periodic n³ box)
  double k0 = 0.1;  // spectral peak scale, radians per cell (wavelength ~63 cells)
  // (at 128³ these give a Taylor scale near 10.5 cells and about 1,300 DEs)
  double eta = 2.05;  // dissipation (Kolmogorov-like) length, cells
  std::uint64_t seed = 7;
};

// The shell spectrum E(k) ∝ (k/k0)⁴ (1 + (k/k0)²)^(−17/6) exp(−5.2 k η): k⁴ at large scales,
// k^(−5/3) in the inertial range, cut off near 1/η.
double grf_spectrum(double k, double k0, double eta);

// A Gaussian random field with that spectrum on a periodic n³ grid: white noise filtered in
// Fourier space (FFTW), normalised to zero mean and unit variance. Deterministic for a seed.
ScalarField gaussian_random_field(const GrfParameters& p);

// φ = a cos x + b cos y + c cos z on [0, 2π)³ sampled at cell centres x_i = (i + ½)·2π/n, so no
// grid point lies on a DE boundary; with spacing (2π/n)·scale, so the box is [0, 2π·scale).
// Its DEs are exactly the boxes between the planes x, y, z ∈ {0, π}·scale.
ScalarField cosine_field(int n, double a = 1, double b = 1, double c = 1, Vec3d scale = {1, 1, 1});

}  // namespace de
