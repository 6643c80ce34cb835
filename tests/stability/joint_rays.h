// Watertightness at the joints: for one bend of a centre line, shoot rays from far away at
// points well inside the tube near the joint and check what they hit first. A closed tube gives
// every such ray a front-facing hit before it reaches its point; a ray that reaches it unhit saw
// through a gap, and a first hit whose normal faces along the ray is a back face (the inside of
// an open or folded surface). Used by de-bench-joints (tests/bench/joint_quality.cpp) and the
// unit tests, with fresh random inputs per seed.
//
// The ideal tube is built here from its definition, independently of core/geometry: three
// samples c0 = −L·t0, c1 = 0, c2 = L·t1 with the bend θ between t0 and t1 (then turned to a
// random orientation in space); the section at sample 1 is sample 0's carried along the bend
// and turned by δ about t1, the one at sample 2 turned by δ' again, radii changing by up to the
// subdivision ratio. Target points lie within 0.9 of the ellipse interpolated geometrically
// (angle and radii linear along the segment) at arc length up to one section radius from the
// joint, each on its own segment's side of the plane bisecting the bend.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/tubelet.h"

namespace de::stability {

struct JointCase {
  double bend = 0;          // θ, radians
  double eccentricity = 1;  // r1 / r2 at sample 0
};

// Where the rays come from. `random`: any direction, at targets near the joint. The others aim
// at targets in the plane bisecting the bend (near the joint's centre, where both joined modes
// hold it): `in_plane` along directions lying in that plane, where each of the
// two tubelets holds the plane in its own rounding; `near_plane` tilted off it by 10⁻⁷ to 10⁻²
// radians; `binormal` along the bend's binormal (the view straight down on a bend).
enum class JointAim { random, in_plane, near_plane, binormal };
inline constexpr JointAim kJointAims[] = {JointAim::random, JointAim::in_plane, JointAim::near_plane, JointAim::binormal};
const char* joint_aim_name(JointAim a);

struct JointCounts {
  std::uint64_t rays = 0;
  std::uint64_t see_through = 0;   // no hit before the target point
  std::uint64_t back_face = 0;     // the first hit's normal faces along the ray
  std::uint64_t round_joints = 0;  // tubelets with a round joint, over all elements built
  double per_million(std::uint64_t n) const { return rays ? 1e6 * double(n) / double(rays) : 0; }
};

// `elements` random bends of the case, `rays_per_element` rays each, built with `settings`.
JointCounts measure_joint(const JointCase& c, const TubeletSettings& settings, int elements, int rays_per_element,
                          std::uint64_t seed, JointAim aim = JointAim::random);

}  // namespace de::stability
