// The DE approximation of the paper's §3: a centre line through the centres of gravity of the
// isopoints at adaptively chosen scalar levels, and an elliptical cross section at each of its
// samples from the covariance of the trajectories' crossings with the plane ⊥ the centre line.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "approx/extract/de_extraction.h"
#include "core/geometry/element.h"

namespace de {

class ApproximationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ApproximationSettings {
  double delta_e = 5;               // centre-line error bound δ_e, in cell edge lengths
  double min_level_interval = 1.0 / 1024;  // floor on τ − σ: refinement stops there
  double cell = 1;                  // physical length of a cell edge (δ_e is multiplied by it)
  // Beyond the paper, each off by default (off reproduces the paper exactly):
  bool strict = false;                  // also hold the centre-line error to δ_e at 256 dense levels
  bool orientation_continuity = false;  // choose the axes' sign/swap that turns least
  double radius_scale = 1;              // r = k·√λ
  double min_radius = 0;                // floor on radii, cells
};

// The levels the refinement tested (each a midpoint μ of a segment (σ, τ)) with the midpoint
// error it found: the paper's guarantee is that every accepted segment's error is ≤ δ_e.
struct LevelCheck {
  double sigma, tau, mu;
  double error;  // ‖c_μ − (c_σ + c_τ)/2‖, physical
  bool split;
};

struct ApproximationResult {
  Element element;
  std::vector<LevelCheck> checks;
};

// One element from its trajectories (each running from the minimum to the maximum, φ rising),
// with the element's scalar range for the normalisation σ = (φ − φ_min)/(φ_max − φ_min).
// Throws ApproximationError (naming the problem) when the trajectories cannot define a centre
// line (none, all points equal); never loops forever or returns NaN.
ApproximationResult approximate_element(const std::vector<Trajectory>& trajectories, std::uint64_t id, double phi_min,
                                        double phi_max, const ApproximationSettings& s);

// The centre of gravity of the isopoints at level σ (exposed for the error metrics and tests).
Vec3d isopoint_centre(const std::vector<Trajectory>& trajectories, double phi_min, double phi_max, double sigma);

}  // namespace de
