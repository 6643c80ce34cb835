// Following a gradient trajectory from a point up to a maximum or down to a minimum (paper
// §3.1, after Wang & Peters): RK4 along the unit gradient on the interpolated gradient field,
// the step halved whenever it would overshoot (the flow at its end points back), until it is
// below min_step: the trajectory has reached a critical point. A divergence test of the normalised gradient, backed
// by the sign of the Hessian, tells a sink (the extremum sought) from a saddle; at a saddle or
// on a plateau the point is kicked off and the trajectory goes on.
#pragma once

#include <cstdint>
#include <vector>

#include "approx/extract/gradient_field.h"

namespace de {

struct TrajectorySettings {
  double step = 0.5;       // RK4 step, cells
  double min_step = 0.01;  // convergence: every step this long overshoots, cells
  int max_steps = 20000;
  int max_kicks = 8;
};

struct TrajectoryEnd {
  bool reached = false;  // false: no extremum within max_steps / max_kicks
  bool merged = false;   // the end was taken from KnownEnds, not reached
  Vec3d position;        // index coordinates, unwrapped (continuous from the start)
  int steps = 0, kicks = 0;
};

// Ends already known from where a trajectory is (trajectory merging, known_end_cells.h): asked
// after every accepted step; true stops the trajectory with that end (index coordinates,
// continuous with p).
class KnownEnds {
 public:
  virtual bool end_from(const Vec3d& p, Vec3d& end) const = 0;

 protected:
  ~KnownEnds() = default;
};

// Where a trajectory is between two steps: all that another rank needs to go on with it where
// this one left it (trajectory_handoff.h), so that it ends where it would in one process.
struct TrajectoryState {
  Vec3d p;        // index coordinates, unwrapped
  Vec3d k1_next;  // the flow at p, when have_k1 (the next step's first stage)
  double step = 0;
  std::uint64_t kick_seed = 0;
  std::int32_t steps = 0, kicks = 0;
  std::int32_t run = 0;  // accepted steps since the step last grew or overshot (it can pass 255)
  std::int8_t direction = 1;
  bool have_k1 = false;
  bool check_known = false;  // KnownEnds is yet to be asked about p (the last step's end)
};

TrajectoryState start_trajectory(const GridShape& f, const Vec3d& start, int direction, const TrajectorySettings& s,
                                 std::uint64_t kick_seed);

// The z planes a rank owns, [first, end): a trajectory steps on there while the cell below its
// position (as GradientField locates it, wrapped or clamped) starts on one of them.
struct OwnedPlanes {
  int first = 0, end = 0;
  bool hold(const GridShape& f, double z) const;
};
// The plane a position's z lies on: the lower plane of its cell.
int plane_of(const GridShape& f, double z);

// Steps a trajectory on while `owned` holds its position: true when it has ended (`end` says
// how), false when it has left them (`state` says where it stands). The gradient must be held
// 1 plane below and 2 above the owned planes (a step reaches half a cell, an RK4 stage's cell
// one more). `known` may be null (trace in full). When `path` is given, it goes on as
// follow_gradient's (the start is added when it is empty).
bool continue_trajectory(const GradientField& g, const TrajectorySettings& s, const KnownEnds* known, const OwnedPlanes& owned,
                         TrajectoryState& state, TrajectoryEnd& end, std::vector<Vec3d>* path = nullptr, double spacing = 0.3);

// direction +1 ascends to a maximum, −1 descends to a minimum. When `path` is given, it gets
// the start, every point at least `spacing` cells from the previous one, and the end.
TrajectoryEnd follow_gradient(const GradientField& g, const Vec3d& start, int direction, const TrajectorySettings& s,
                              std::uint64_t kick_seed, std::vector<Vec3d>* path = nullptr, double spacing = 0.3);
// The same, stopping early where `known` knows the end (no path: it would be cut short).
TrajectoryEnd follow_gradient(const GradientField& g, const Vec3d& start, int direction, const TrajectorySettings& s,
                              std::uint64_t kick_seed, const KnownEnds& known);

// The divergence test and Hessian at a critical point: is p a sink of the flow along
// direction·∇φ (a maximum for +1, a minimum for −1)?
bool is_sink(const GradientField& g, const Vec3d& p, int direction);

}  // namespace de
