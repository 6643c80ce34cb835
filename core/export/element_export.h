// Elements as VTK data sets (de-export): the centre lines as poly-lines, one per element, with
// each sample's r1, r2, q1, q2, σ, scalar value φ and element id as point data; and the tubelet
// surfaces as triangles, each section drawn as a ring of `ring_points` points (every tubelet
// from its start plane to its end plane, so that mitred neighbours meet in the same ellipse),
// with the element id and segment as cell data; closed element ends are polygons of their ring.
#pragma once

#include <vector>

#include "core/export/vtk_polydata.h"
#include "core/geometry/element.h"
#include "core/geometry/tubelet.h"

namespace de {

VtkPolyData centre_lines(const std::vector<const Element*>& elements);

struct SurfaceSettings {
  int ring_points = 16;       // points around each section (≥ 3)
  int rings_per_tubelet = 2;  // sections along each tubelet, its two ends included (≥ 2)
  TubeletSettings tubelets;   // how the elements become tubelets (the renderer's defaults)
};
inline constexpr int kMaxRingPoints = 1024, kMaxRingsPerTubelet = 256;

// Round joints (bends sharper than the mitre limit, or JointMode::round) are left out: their
// spheroids are not drawn. Throws std::invalid_argument for settings out of range.
VtkPolyData tubelet_surfaces(const std::vector<const Element*>& elements, const SurfaceSettings& s);

}  // namespace de
