// The data model of a compact DE approximation (paper §3): an element is an ordered list of
// samples along its centre line, each with an elliptical cross section. Coordinates are in grid
// cell edge lengths. The on-disk form is protocol/dee-format.md; this is the in-memory form.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/util/coordinate_limit.h"
#include "core/util/vec3.h"

namespace de {

// One centre-line sample (c, q1, q2, r1, r2) at scalar level sigma.
// q1, q2 and the centre-line tangent at c form a right-handed orthonormal frame:
// q2 = tangent × q1. The tangent at sample k is that of the segment starting there
// (c[k+1] − c[k]); the last sample takes the previous one's.
struct Sample {
  Vec3d c;           // centre
  Vec3d q1, q2;      // ellipse axes (unit, ⊥ tangent)
  double r1 = 0;     // radius along q1 (≥ 0)
  double r2 = 0;     // radius along q2 (≥ 0)
  double sigma = 0;  // scalar level, normalised per element to [0, 1], non-decreasing along the element
};

struct Element {
  std::uint64_t id = 0;           // unique within a data set
  double phi_min = 0;             // scalar value at the minimum (σ = 0)
  double phi_max = 0;             // scalar value at the maximum (σ = 1)
  std::uint64_t grid_points = 0;  // grid points labelled with this element (0: unknown)
  std::vector<Sample> samples;    // at least two, consecutive centres distinct
};

struct DataSet {
  double cell_size = 1.0;  // physical length of one grid cell edge
  std::string metadata;    // free UTF-8 text (JSON by convention): provenance, settings
  std::vector<Element> elements;
};

// The tangent of the centre line at sample k, as the data model defines it.
Vec3d sample_tangent(const Element& e, std::size_t k);

// The invariants of an element, checked by the .dee writer (with q2) and reader (q2 derived).
// Returns "" when the element is valid, else what is wrong and where ("sample 3: r1 is negative
// (-0.5)"); the caller adds the file and element.
enum class AxisCheck { q1_only, q1_and_q2 };
std::string check_element(const Element& e, AxisCheck axes);

}  // namespace de
