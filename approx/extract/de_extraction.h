// Dissipation-element extraction (paper §3.1, Wang & Peters 2006): from every grid point follow
// the gradient trajectory up to a maximum and down to a minimum; grid points whose trajectories
// end at the same pair of extrema form one DE. On a periodic grid two DEs can share a pair, so a
// DE is keyed by the pair and the unwrapped min→max displacement (in whole periods). Most
// trajectories stop early, where those of a coarser lattice already agree on their end
// (ExtractionSettings::merge_levels, known_end_cells.h).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "approx/comm/communicator.h"
#include "approx/extract/gradient_trajectory.h"
#include "approx/extract/slab_decomposition.h"
#include "approx/extract/trajectory_handoff.h"
#include "approx/field/scalar_field.h"

namespace de {

struct ExtractionSettings {
  TrajectorySettings trajectory;
  double merge_radius = 0.2;       // end points closer than this (cells) are one extremum
  std::optional<double> crossing;  // keep only DEs with φ_min < crossing < φ_max
  int threads = 0;                 // 0: all cores
  // Trajectory merging (known_end_cells.h): the grid is traced coarse to fine in this many
  // levels, the coarsest (every 2^(levels−1)-th point on each axis) in full; a finer level's
  // trajectory stops in a cell of the level above whose corners' trajectories all ended at one
  // extremum, and takes that. 1 traces every trajectory to its end. On the 128³ random field of
  // tests/bench/extract_bench.py (--compare-full) two levels need a fifth of the steps, move
  // 0.01% of the labels and lose no DE; more levels save a little more but miss DEs of a few
  // dozen grid points whose extremum lies between the coarse points (4: 7 of 1297, ≤ 45 points).
  // Rougher fields fare worse: with features a third that size (32³, k0 = 0.3) up to 0.6% of
  // the labels move and DEs of up to 10 grid points go missing.
  int merge_levels = 2;
  // Trajectories under way on a rank at once (trajectory_handoff.h): the memory they take, ~140
  // bytes each with their ends, is this many, not a share of the grid. Results do not depend on it.
  std::size_t max_walkers = HandoffRounds::kMaxWalkers;
  // Progress callback (fraction done), called from one thread now and then; may be empty.
  std::function<void(double)> progress;
};

struct Extremum {
  Vec3d position;  // index coordinates, folded into the grid
  double value = 0;
  bool is_max = false;
};

struct DissipationElement {
  std::uint64_t id = 0;
  std::int32_t min_extremum = -1, max_extremum = -1;  // positions in ExtractionResult::extrema
  std::array<int, 3> periods{0, 0, 0};                // whole periods from the min's image to the max's
  Vec3d min_position, max_position;                   // physical; the max in the min's frame
  double phi_min = 0, phi_max = 0;
  double linear_length = 0;  // |max − min|, physical
  std::uint64_t grid_points = 0;
  double scalar_difference() const { return phi_max - phi_min; }
};

struct ExtractionResult {
  std::vector<Extremum> extrema;
  std::vector<DissipationElement> elements;  // sorted by id
  // Per grid point (x fastest): position in `elements`, or −1 (trajectory failed, or the DE
  // was filtered out by `crossing`). On a rank of a distributed extraction, those of its own
  // planes only, from grid index labels_first.
  std::vector<std::int32_t> labels;
  std::size_t labels_first = 0;
  std::uint64_t unassigned = 0;  // grid points whose trajectories did not reach an extremum
  std::uint64_t trajectories = 0;
  std::uint64_t merged = 0;  // trajectories that stopped early, taking a known end
  std::uint64_t steps = 0;   // RK4 steps of all trajectories (accepted or not): the work done
  // Over ranks: trajectories handed from one to another, the most hand-offs of one, the rounds
  // of exchange that took, and the bytes this rank sent in them.
  std::uint64_t handoffs = 0, most_handoffs = 0, exchange_rounds = 0, bytes_sent = 0;
};

ExtractionResult extract_dissipation_elements(const ScalarField& f, const ExtractionSettings& s);

// One rank's part of a distributed extraction, the same result as one process: `g` holds the
// gradient of slabs.gradient_planes(comm.rank()) (and φ around it), `slabs` cuts the grid into
// comm.size() slabs aligned to the coarsest merge stride. Collective: every rank calls it. The
// extrema, elements and counts are the whole extraction's, on every rank; the labels are those
// of the rank's own planes. Trajectories that leave a slab are handed to the rank that owns
// where they went, and their ends come back to the rank of their seed.
ExtractionResult extract_dissipation_elements(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs,
                                              const ExtractionSettings& s);
// The same in two steps, so that a rank need not hold the gradient and φ at once
// (de-extract): find_seed_extrema (seed_extrema.h) traces with the gradient and lets go of it;
// label_elements names the DEs and labels the grid points, with φ at the extrema from the
// rank's block (slabs.field_planes). Collective.
struct SeedExtrema;
ExtractionResult label_elements(const Communicator& comm, const FieldBlock& phi, const SlabDecomposition& slabs,
                                const ExtractionSettings& s, SeedExtrema&& seeds);
// The slab alignment for `s`: the coarsest stride of trajectory merging.
int merge_alignment(const ExtractionSettings& s);

// A trajectory as stored: physical points with φ, from the DE's minimum to its maximum
// (trajectory_store.h).
struct TrajectoryPoint {
  Vec3d position;
  double phi;
};
using Trajectory = std::vector<TrajectoryPoint>;

// Whole periods between an unwrapped end point and an extremum's folded position (0 on a
// non-periodic grid).
std::array<int, 3> periods_of(const GridShape& f, const Vec3d& end, const Vec3d& canonical);

// The seed used for kicks of the trajectory from grid point (i, j, k) in `direction` (−1, +1):
// the same for the ends traced and the trajectories stored, each direction its own stream.
std::uint64_t seed_key(const GridShape& f, int i, int j, int k, int direction);

}  // namespace de
