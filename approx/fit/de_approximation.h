// The DE approximation of the paper's §3: a centre line through the centres of gravity of the
// isopoints at adaptively chosen scalar levels, and an elliptical cross section at each of its
// samples from the covariance of the trajectories' crossings with the plane ⊥ the centre line:
// r_i = √λ_i as in the paper, or calibrated to hold a chosen share of those crossings
// (approx/fit/section_radii.h).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "approx/extract/de_extraction.h"
#include "approx/fit/section_radii.h"
#include "core/geometry/element.h"

namespace de {

class ApproximationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ApproximationSettings {
  double delta_e = 5;                      // centre-line error bound δ_e, in cell edge lengths
  double min_level_interval = 1.0 / 1024;  // floor on τ − σ: refinement stops there
  double cell = 1;                         // physical length of a cell edge (δ_e is multiplied by it)
  // Beyond the paper, each off by default (off, with paper sections, reproduces the paper exactly):
  bool strict = false;                  // also hold the centre-line error to δ_e at 256 dense levels
  bool orientation_continuity = false;  // choose the axes' sign/swap that turns least
  double radius_scale = 1;              // r = k·√λ (calibrated: a factor on the calibrated radii)
  double min_radius = 0;                // floor on radii, cells
  // The sections' radii (approx/fit/section_radii.h): the paper's √λ, or each ellipse scaled so
  // that the share section_coverage of its own isopoints lies inside it. Calibrated by default,
  // because the paper's tubes fill only a quarter to a third of their elements' volume. q = 0.8
  // is the largest share (of 0.5, 0.6, …, 0.9) at which, on the 128³ Gaussian field and 64³ and
  // 128³ DNS fields at δ_e = 5, the tube is still no larger than its element (0.78, 0.97 and
  // 0.95 of its labelled grid points), so it takes no more of its neighbours than it leaves out
  // of itself; from 0.8 to 0.9 the added shell is only a quarter to a third the element's own.
  SectionRadii sections = SectionRadii::calibrated;
  double section_coverage = 0.8;  // q ∈ (0, 1]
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

// isopoint_centre at each of the `levels` (≥ 2) levels σ_l = l/(levels − 1), in one pass along
// each trajectory: the same values, bit for bit, for the cost of one search instead of `levels`.
std::vector<Vec3d> isopoint_centres(const std::vector<Trajectory>& trajectories, double phi_min, double phi_max, int levels);

}  // namespace de
