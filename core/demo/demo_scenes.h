// Built-in scenes, so that core can be tested and shown without approx/: simple shapes whose
// geometry is known in closed form, and a random population shaped like real DEs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/element.h"

namespace de {

// A straight tube along +x from the origin with constant radii r1 (along y) and r2 (along z).
Element straight_tube(std::uint64_t id, double length, double r1, double r2, int samples);

// A helix around +z (major radius R, rise per turn `pitch`) whose elliptical section (r1, r2)
// turns `section_turns` times about the centre line over the whole helix.
Element helix(std::uint64_t id, double R, double pitch, double turns, double r1, double r2, double section_turns, int samples);

// A closed ring of major radius R in the z = 0 plane with a circular section of radius r.
Element torus(std::uint64_t id, double R, double r, int samples);

// `count` random DE-like elements in the box [0, extent]³: smooth random centre lines, radii that
// vanish towards both extrema (where all trajectories meet) and peak in between, eccentric and
// slowly turning sections. Deterministic for a seed.
DataSet random_population(int count, std::uint64_t seed, double extent = 128);

// The named demo scenes: "straight", "helix", "torus", "population".
DataSet demo_scene(const std::string& name, std::uint64_t seed = 1);
const std::vector<std::string>& demo_scene_names();

// Samples along a polyline with frames carried along it by parallel transport (no twist), the
// section turned by angle[k] from the transported frame. Centres must be pairwise distinct
// consecutively; sigma runs from 0 to 1 evenly.
Element element_along(std::uint64_t id, const std::vector<Vec3d>& centres, const std::vector<double>& angle,
                      const std::vector<double>& r1, const std::vector<double>& r2);

}  // namespace de
