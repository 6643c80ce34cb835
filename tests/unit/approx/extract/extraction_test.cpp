// DE extraction on fields with known answers: the cosine field's DEs are exactly the boxes
// between the planes x, y, z ∈ {0, π} (8 per period, linear length π√3), and a scaled cosine
// field gives scaled boxes. Also: stored trajectories, the crossing filter, determinism, the
// trajectory file, and trajectory merging (known_end_cells.h) with its parts: the gradient
// sampler, early termination in follow_gradient, and the known cells.
#include "approx/extract/de_extraction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "approx/extract/extraction_statistics.h"
#include "approx/extract/known_end_cells.h"
#include "approx/extract/seed_extrema.h"
#include "approx/extract/trajectory_file.h"
#include "approx/extract/trajectory_store.h"
#include "approx/field/field_io.h"
#include "approx/field/synthetic_fields.h"
#include "core/util/random.h"
#include "tests/unit/support/temp_dir.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr double kPi = std::numbers::pi;

// Distance in cells between two physical points on the cosine grid, modulo the period.
double periodic_cells(const ScalarField& f, const Vec3d& a, const Vec3d& b) {
  Vec3d d{(a.x - b.x) / f.spacing.x, (a.y - b.y) / f.spacing.y, (a.z - b.z) / f.spacing.z};
  d.x -= f.dims[0] * std::round(d.x / f.dims[0]);
  d.y -= f.dims[1] * std::round(d.y / f.dims[1]);
  d.z -= f.dims[2] * std::round(d.z / f.dims[2]);
  return length(d);
}

// Grid point (i, j, k) sits at (i, j, k)·spacing, i.e. at the cosine's (i + ½)·h: the extrema
// x = 0 and x = π of the cosine are at −½ cell and n/2 − ½ cells.
Vec3d cosine_max(const ScalarField& f) { return {-0.5 * f.spacing.x, -0.5 * f.spacing.y, -0.5 * f.spacing.z}; }
Vec3d cosine_min(const ScalarField& f) {
  return {(f.dims[0] / 2 - 0.5) * f.spacing.x, (f.dims[1] / 2 - 0.5) * f.spacing.y, (f.dims[2] / 2 - 0.5) * f.spacing.z};
}

class Cosine64 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    field_ = new ScalarField(cosine_field(64));
    result_ = new ExtractionResult(extract_dissipation_elements(*field_, {}));
  }
  static void TearDownTestSuite() {
    delete result_;
    delete field_;
  }
  static ScalarField* field_;
  static ExtractionResult* result_;
};
ScalarField* Cosine64::field_ = nullptr;
ExtractionResult* Cosine64::result_ = nullptr;

TEST_F(Cosine64, EightBoxesOf32768GridPoints) {
  const ExtractionResult& r = *result_;
  EXPECT_EQ(r.unassigned, 0u);
  ASSERT_EQ(r.elements.size(), 8u);
  for (const DissipationElement& e : r.elements) {
    EXPECT_EQ(e.grid_points, 32768u);
    EXPECT_NEAR(e.linear_length, kPi * std::sqrt(3.0), 0.01);
    EXPECT_GT(e.phi_max - e.phi_min, 5.9);
  }
  // One maximum and one minimum per period, where the cosine has them.
  ASSERT_EQ(r.extrema.size(), 2u);
  for (const Extremum& x : r.extrema) {
    const Vec3d pos{x.position.x * field_->spacing.x, x.position.y * field_->spacing.y, x.position.z * field_->spacing.z};
    EXPECT_LT(periodic_cells(*field_, pos, x.is_max ? cosine_max(*field_) : cosine_min(*field_)), 0.2);
  }
  // The label volume is the boxes: grid points on the same side of both planes on every axis
  // share a label.
  const auto& L = r.labels;
  const ScalarField& f = *field_;
  EXPECT_EQ(L[f.index(5, 5, 5)], L[f.index(25, 30, 1)]);
  EXPECT_NE(L[f.index(5, 5, 5)], L[f.index(40, 5, 5)]);
  EXPECT_NE(L[f.index(5, 5, 5)], L[f.index(5, 40, 5)]);
  EXPECT_EQ(L[f.index(40, 40, 40)], L[f.index(63, 32, 50)]);
}

TEST_F(Cosine64, StoredTrajectoriesEndAtTheTrueExtrema) {
  TempDir dir;
  StorageSettings s;
  s.max_per_element = 40;
  const StorageSummary summary = store_trajectories(dir.file("des.h5"), *field_, *result_, s, "cosine 64");
  EXPECT_EQ(summary.failed, 0u);
  const TrajectoryFile file(dir.file("des.h5"));
  ASSERT_EQ(file.elements().size(), 8u);
  EXPECT_EQ(file.trajectory_count(), summary.trajectories);
  for (std::size_t e = 0; e < 8; ++e) {
    const StoredElement& se = file.elements()[e];
    EXPECT_EQ(se.grid_points, 32768u);
    EXPECT_NEAR(se.linear_length, kPi * std::sqrt(3.0), 0.01);
    const auto trajectories = file.load(e);
    ASSERT_EQ(trajectories.size(), 40u);
    for (const Trajectory& t : trajectories) {
      ASSERT_GE(t.size(), 2u);
      EXPECT_LT(periodic_cells(*field_, t.front().position, cosine_min(*field_)), 0.2);
      EXPECT_LT(periodic_cells(*field_, t.back().position, cosine_max(*field_)), 0.2);
      // In the element's frame: the trajectory starts at the element's minimum.
      EXPECT_LT(length(t.front().position - se.min_position) / field_->spacing.x, 0.2);
      for (std::size_t i = 1; i < t.size(); ++i) EXPECT_GE(t[i].phi, t[i - 1].phi - 1e-3) << "φ must rise along it";
    }
  }
}

TEST(Extraction, ScaledCosineGivesScaledBoxes) {
  const Vec3d scale{1, 2, 0.5};
  const ScalarField f = cosine_field(32, 1, 1, 1, scale);
  const ExtractionResult r = extract_dissipation_elements(f, {});
  ASSERT_EQ(r.elements.size(), 8u);
  for (const DissipationElement& e : r.elements) {
    EXPECT_EQ(e.grid_points, 4096u);
    EXPECT_NEAR(e.linear_length, kPi * std::sqrt(1 + 4 + 0.25), 0.02);
    const Vec3d d = e.max_position - e.min_position;
    EXPECT_NEAR(std::fabs(d.x), kPi * scale.x, 0.02);
    EXPECT_NEAR(std::fabs(d.y), kPi * scale.y, 0.02);
    EXPECT_NEAR(std::fabs(d.z), kPi * scale.z, 0.02);
  }
}

TEST(Extraction, CrossingKeepsOnlyDEsThatCrossTheLevel) {
  const ScalarField f = gaussian_random_field({32, 0.25, 1.2, test_seed()});
  const ExtractionResult all = extract_dissipation_elements(f, {});
  std::vector<double> tops;
  for (const DissipationElement& e : all.elements) tops.push_back(e.phi_max);
  std::sort(tops.begin(), tops.end());
  const double level = tops[tops.size() / 2];  // about half the DEs reach above it
  ExtractionSettings s;
  s.crossing = level;
  const ExtractionResult some = extract_dissipation_elements(f, s);
  ASSERT_GT(all.elements.size(), some.elements.size());
  ASSERT_GT(some.elements.size(), 0u);
  std::size_t crossing = 0;
  for (const DissipationElement& e : all.elements) crossing += e.phi_min < level && level < e.phi_max;
  EXPECT_EQ(some.elements.size(), crossing);
  for (const DissipationElement& e : some.elements) EXPECT_TRUE(e.phi_min < level && level < e.phi_max);
  std::uint64_t labelled = 0;
  for (std::int32_t l : some.labels) labelled += l >= 0;
  std::uint64_t expected = 0;
  for (const DissipationElement& e : some.elements) expected += e.grid_points;
  EXPECT_EQ(labelled, expected);
}

TEST(Extraction, SameResultOnOneThreadAndOnAll) {
  const ScalarField f = gaussian_random_field({24, 0.3, 1.0, test_seed()});
  ExtractionSettings one;
  one.threads = 1;
  const ExtractionResult a = extract_dissipation_elements(f, one), b = extract_dissipation_elements(f, {});
  ASSERT_EQ(a.elements.size(), b.elements.size());
  EXPECT_EQ(a.labels, b.labels);
  for (std::size_t i = 0; i < a.elements.size(); ++i) {
    EXPECT_EQ(a.elements[i].id, b.elements[i].id);
    EXPECT_EQ(a.elements[i].grid_points, b.elements[i].grid_points);
    EXPECT_EQ(a.elements[i].linear_length, b.elements[i].linear_length);
  }
  EXPECT_EQ(a.unassigned, b.unassigned);
}

TEST(TrajectoryFile, RejectsWhatIsNotOneAndLeavesNoHalfFile) {
  TempDir dir;
  const ScalarField f = cosine_field(16);
  const ExtractionResult r = extract_dissipation_elements(f, {});
  {
    TrajectoryFileWriter w(dir.file("half.h5"), f, "test");
    w.add_element({});
    // destroyed before finish(): as if killed
  }
  EXPECT_EQ(dir.entries(), 0u);
  store_trajectories(dir.file("des.h5"), f, r, {}, "cosine 16");
  EXPECT_NO_THROW(TrajectoryFile(dir.file("des.h5")));
  EXPECT_EQ(TrajectoryFile(dir.file("des.h5")).labels(), r.labels);
  write_field_h5(dir.file("field.h5"), f);
  EXPECT_THROW(TrajectoryFile(dir.file("field.h5")), FieldError) << "a field file is not a trajectory file";
  std::filesystem::copy_file(dir.file("des.h5"), dir.file("cut.h5"));
  std::filesystem::resize_file(dir.file("cut.h5"), std::filesystem::file_size(dir.file("des.h5")) / 3);
  EXPECT_THROW(
      {
        TrajectoryFile t(dir.file("cut.h5"));
        for (std::size_t e = 0; e < t.elements().size(); ++e) t.load(e);
      },
      FieldError);
}

// A non-periodic field ends at its faces: trajectories that meet a face slide along it to a
// constrained extremum. Before, they pushed into the face in place until their step budget ran
// out: a 32³ random field took 80 s and left 64% of its grid points unassigned.
TEST(Extraction, NonPeriodicFieldsEndOnTheirFaces) {
  GrfParameters p;
  p.n = 32;
  p.k0 = 0.25;
  p.seed = test_seed();
  ScalarField f = gaussian_random_field(p);
  f.periodic = false;
  const ExtractionResult r = extract_dissipation_elements(f, {});
  EXPECT_EQ(r.unassigned, 0u);
  EXPECT_GT(r.elements.size(), 10u);
  for (const DissipationElement& e : r.elements) {
    EXPECT_GT(e.linear_length, 0);
    EXPECT_GT(e.phi_max, e.phi_min);
  }
  // Every extremum lies in the box (no unwrapping without periodicity).
  for (const Extremum& x : r.extrema)
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(x.position[a], 0);
      EXPECT_LE(x.position[a], f.dims[a] - 1);
    }
}

TEST(Extraction, NonPeriodicCosineRunsFromTheCentreToEachCorner) {
  // On the box of grid points [½h, 2π − ½h]³ the cosine field has one minimum, at π in each axis,
  // and its maxima where the box is nearest to 0 or 2π on every axis: the eight corners.
  ScalarField f = cosine_field(16);
  f.periodic = false;
  const ExtractionResult r = extract_dissipation_elements(f, {});
  ASSERT_EQ(r.elements.size(), 8u);
  EXPECT_EQ(r.unassigned, 0u);
  const double half_diagonal = length(Vec3d{7.5, 7.5, 7.5}) * f.spacing.x;  // centre (7.5 cells) to a corner
  for (const DissipationElement& e : r.elements) EXPECT_NEAR(e.linear_length, half_diagonal, 0.6 * f.spacing.x);
}

TEST(Extraction, RefusesFieldsWhoseGradientsWouldOverflow) {
  ScalarField f = cosine_field(8);
  f.periodic = false;
  f.values[f.index(2, 3, 4)] = 1e300;
  try {
    extract_dissipation_elements(f, {});
    FAIL() << "extracted a field with a value of 1e300";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("(2, 3, 4) is 1e+300"), std::string::npos) << e.what();
  }
}

TEST(GradientField, ARunOfPlanesHoldsTheWholeFieldsGradientAndRefusesTheRest) {
  // What a rank of a distributed extraction holds (slab_decomposition.h): a run of planes that
  // may wrap round a periodic grid, or stop at a non-periodic one's face.
  for (const bool periodic : {true, false}) {
    ScalarField f = gaussian_random_field({16, 0.3, 1.0, test_seed()});
    f.periodic = periodic;
    const GradientField whole(f);
    const int first = periodic ? -3 : 0, planes = 7;  // planes 13, 14, 15, 0, 1, 2, 3 or 0 .. 6
    const GradientField run(block_of(f, periodic ? first - 1 : 0, planes + (periodic ? 2 : 1)), first, planes);
    std::uint64_t state = test_seed();
    auto uniform = [&] { return unit_double(state = splitmix64(state)); };
    for (int n = 0; n < 2000; ++n) {
      // Positions whose cells' planes the run holds: z in [first, first + planes − 1).
      const Vec3d p{16 * uniform(), 16 * uniform(), first + (planes - 1) * uniform()};
      const Vec3d folded{p.x, p.y, periodic ? p.z + (p.z < 0 ? 16 : 0) : p.z};
      EXPECT_TRUE(run.gradient(p) == whole.gradient(folded)) << "z = " << p.z;
      EXPECT_EQ(run.value(p), whole.value(folded)) << "z = " << p.z;
    }
    EXPECT_THROW(run.gradient({4, 4, first + planes + 0.5}), std::logic_error);
    EXPECT_THROW(run.gradient({4, 4, periodic ? 9.5 : 8.5}), std::logic_error);
  }
  // The φ block must hold a plane on either side of the gradient's (or reach the face).
  const ScalarField f = gaussian_random_field({16, 0.3, 1.0, test_seed()});
  EXPECT_THROW(GradientField(block_of(f, 2, 5), 2, 5), std::invalid_argument);
}

TEST(GradientField, ReleasedPhiFreesItsValuesAndKeepsTheGradient) {
  const ScalarField f = gaussian_random_field({16, 0.3, 1.0, test_seed()});
  const GradientField whole(f);
  GradientField released(f);
  released.release_phi();
  EXPECT_THROW(released.value({4, 4, 4}), std::logic_error) << "φ is not read after it was let go of";
  EXPECT_THROW(released.phi(), std::logic_error);
  EXPECT_TRUE(released.gradient({4.5, 3.25, 7.75}) == whole.gradient({4.5, 3.25, 7.75}));
  EXPECT_EQ(released.field().dims[2], 16) << "the shape outlives φ";
  // φ interpolated from a block alone: GradientField's bits.
  const FieldBlock block = block_of(f, 0, 16);
  for (const Vec3d p : {Vec3d{0.3, 15.7, 2.2}, Vec3d{-1.5, 3, 16.5}, Vec3d{7, 7, 7}})
    EXPECT_EQ(interpolate_phi(block, p), whole.value(p));
  EXPECT_THROW(interpolate_phi(block_of(f, 0, 4), {1, 1, 6.5}), std::logic_error) << "a plane the block lacks";
}

TEST(Extraction, InTwoStepsTheGradientIsFreedAndTheResultIsTheSame) {
  // de-extract's way (seed_extrema.h): the gradient is handed over and freed inside, then the
  // DEs are named from a block of φ alone.
  const ScalarField f = gaussian_random_field({24, 0.3, 1.0, test_seed()});
  const ExtractionResult whole = extract_dissipation_elements(f, {});
  const SlabDecomposition slabs(f, 1, merge_alignment({}));
  auto g = std::make_shared<GradientField>(f);
  g->release_phi();
  const std::weak_ptr<GradientField> watch = g;
  SeedExtrema seeds = find_seed_extrema(Communicator::self(), std::move(g), slabs, {});
  EXPECT_TRUE(watch.expired()) << "the gradient is freed once the trajectories have ended";
  const ExtractionResult steps = label_elements(Communicator::self(), block_of(f, 0, f.dims[2]), slabs, {}, std::move(seeds));
  EXPECT_EQ(steps.labels, whole.labels);
  ASSERT_EQ(steps.elements.size(), whole.elements.size());
  for (std::size_t i = 0; i < whole.elements.size(); ++i) {
    EXPECT_EQ(steps.elements[i].min_extremum, whole.elements[i].min_extremum);
    EXPECT_EQ(steps.elements[i].periods, whole.elements[i].periods);
    EXPECT_EQ(steps.elements[i].phi_max, whole.elements[i].phi_max);
  }
  EXPECT_EQ(steps.steps, whole.steps);
}

TEST(SeedExtrema, ImageIndicesWidenAndKeepEveryIndex) {
  ImageIndices i;
  i.assign(70000);
  for (std::size_t n = 0; n < 70000; n += 2) i.set(n, std::int32_t(n));
  i.set(7, -1);
  EXPECT_TRUE(i.wide()) << "index 65,536 needs 4 bytes";
  for (std::size_t n = 0; n < 70000; ++n) ASSERT_EQ(i[n], n % 2 ? -1 : std::int32_t(n)) << n;
  i.assign(3);
  EXPECT_FALSE(i.wide());
  i.set(1, 65534);
  EXPECT_FALSE(i.wide()) << "the last index 2 bytes hold";
  EXPECT_EQ(i[1], 65534);
  EXPECT_EQ(i[0], -1);
}

// --- Trajectory merging -------------------------------------------------------------------

TEST(GradientField, SamplerGivesTheGradientsOfTheField) {
  // The sampler keeps the last cell's corners: along a walk of small steps (mostly the same
  // cell), jumps (a new cell), and positions outside a periodic box or beyond a non-periodic one.
  for (const bool periodic : {true, false}) {
    ScalarField f = gaussian_random_field({16, 0.3, 1.0, test_seed()});
    f.periodic = periodic;
    const GradientField g(f);
    GradientField::Sampler sampler(g);
    std::uint64_t state = test_seed();
    auto uniform = [&] { return unit_double(state = splitmix64(state)); };
    Vec3d p{3.5, 7.25, 12.0};
    for (int n = 0; n < 5000; ++n) {
      if (n % 50 == 0) p = {40 * uniform() - 12, 40 * uniform() - 12, 40 * uniform() - 12};
      else p += Vec3d{0.3 * uniform() - 0.15, 0.3 * uniform() - 0.15, 0.3 * uniform() - 0.15};
      const Vec3d a = sampler.gradient(p), b = g.gradient(p);
      // Up to rounding: the compiler may fuse multiplies and adds differently where it inlines.
      ASSERT_LT(length(a - b), 1e-12 * (1 + length(b))) << "at (" << p.x << ", " << p.y << ", " << p.z << ")";
    }
  }
}

// Ends known everywhere (or nowhere), for follow_gradient's side of merging.
class EverywhereKnown final : public KnownEnds {
 public:
  explicit EverywhereKnown(bool known) : known_(known) {}
  bool end_from(const Vec3d& p, Vec3d& end) const override {
    ++asked;
    end = p + Vec3d{100, 0, 0};
    return known_;
  }
  mutable int asked = 0;

 private:
  bool known_;
};

TEST(TrajectoryMerging, StopsAfterTheFirstStepInAKnownCell) {
  const ScalarField f = cosine_field(32);
  const GradientField g(f);
  const Vec3d start{5, 6, 7};
  const TrajectoryEnd full = follow_gradient(g, start, +1, {}, 1);
  ASSERT_TRUE(full.reached);
  EXPECT_FALSE(full.merged);

  const EverywhereKnown yes(true);
  const TrajectoryEnd merged = follow_gradient(g, start, +1, {}, 1, yes);
  EXPECT_TRUE(merged.reached);
  EXPECT_TRUE(merged.merged);
  // Not asked at the start (a grid point sits on the faces of several cells), but after the
  // first accepted step.
  EXPECT_GE(merged.steps, 1);
  EXPECT_LT(merged.steps, 4);
  EXPECT_EQ(yes.asked, 1);
  EXPECT_GT(merged.position.x, start.x + 99) << "the known end, not where the trajectory was";

  const EverywhereKnown no(false);
  const TrajectoryEnd traced = follow_gradient(g, start, +1, {}, 1, no);
  EXPECT_FALSE(traced.merged);
  EXPECT_TRUE(traced.position == full.position) << "nothing known: the trajectory of the full trace";
  EXPECT_EQ(traced.steps, full.steps);
  EXPECT_GT(no.asked, 5);
}

// Ends for a periodic 8³ grid where the stride-2 lattice's up-trajectories all reach the
// maximum at (7, 7, 7), each in the image nearest to its grid point: on each axis the corners 0
// and 2 see it at −1, the corners 4 and 6 at 7.
std::vector<PointEnd> ends_towards_one_maximum(const ScalarField& f) {
  std::vector<PointEnd> ends(f.size());
  auto nearest_image = [](int at) { return std::abs(at - 7) <= 4 ? 7.0f : -1.0f; };
  for (int k = 0; k < f.dims[2]; k += 2)
    for (int j = 0; j < f.dims[1]; j += 2)
      for (int i = 0; i < f.dims[0]; i += 2) {
        ends[f.index(i, j, k)].at = {nearest_image(i), nearest_image(j), nearest_image(k)};
      }
  return ends;
}

TEST(TrajectoryMerging, KnownCellsGiveTheirEndInTheImageOfTheTrajectory) {
  const ScalarField f = cosine_field(8);
  const std::vector<PointEnd> ends = ends_towards_one_maximum(f);
  const KnownEndCells up(f, ends, 2, 0.1);
  // On each axis the cell 2..4 sees two images (two DEs on a periodic grid) and is not known;
  // 0..2 sees −1, 4..6 sees 7, and 6..8 sees 7 from both sides: from 6, and from 8 ≡ 0 as −1 + 8.
  EXPECT_EQ(up.known_cells(), 27u);
  Vec3d end;
  ASSERT_TRUE(up.end_from({1.2, 0.5, 4.5}, end));
  EXPECT_TRUE(end == (Vec3d{-1, -1, 7}));
  ASSERT_TRUE(up.end_from({7.5, 0.5, 4.5}, end));
  EXPECT_TRUE(end == (Vec3d{7, -1, 7}));
  ASSERT_TRUE(up.end_from({-0.5, 0.5, 4.5}, end)) << "left of the box: the cell 6..8, one period down";
  EXPECT_TRUE(end == (Vec3d{-1, -1, 7}));
  ASSERT_TRUE(up.end_from({1.2 + 16, 0.5, 4.5 - 8}, end));
  EXPECT_TRUE(end == (Vec3d{-1 + 16, -1, 7 - 8}));
  EXPECT_FALSE(up.end_from({3.0, 0.5, 4.5}, end)) << "a cell over two images";
  const KnownEndCells down(f, std::vector<PointEnd>(f.size()), 2, 0.1);
  EXPECT_EQ(down.known_cells(), 0u) << "no down-trajectory reached anything";
  EXPECT_FALSE(down.end_from({1.2, 0.5, 4.5}, end));
}

TEST(TrajectoryMerging, OneDisagreeingOrFailedCornerLeavesItsCellsUnknown) {
  const ScalarField f = cosine_field(8);
  std::vector<PointEnd> ends = ends_towards_one_maximum(f);
  ends[f.index(2, 2, 2)].at.x += 0.2f;  // beyond the tolerance: of its 8 cells only 0..2³ was known
  ends[f.index(0, 0, 6)] = PointEnd{};  // a corner of 8 known cells, reaching no end
  const KnownEndCells up(f, ends, 2, 0.1);
  EXPECT_EQ(up.known_cells(), 27u - 1 - 8);
  Vec3d end;
  EXPECT_FALSE(up.end_from({1.5, 1.5, 1.5}, end)) << "(2, 2, 2) is a corner";
  EXPECT_TRUE(up.end_from({0.5, 4.5, 4.5}, end)) << "neither is a corner";
  EXPECT_FALSE(up.end_from({1.5, 1.5, 6.5}, end)) << "(0, 0, 6) failed";
  EXPECT_FALSE(up.end_from({7.5, 7.5, 5.0}, end)) << "(8, 8, 6) is (0, 0, 6)";
}

TEST(TrajectoryMerging, NonPeriodicGridsHaveOnlyTheCellsInside) {
  ScalarField f = cosine_field(9);
  f.periodic = false;
  const std::vector<PointEnd> ends(f.size(), PointEnd{{4, 4, 4}});
  const KnownEndCells up(f, ends, 4, 0.1);
  EXPECT_EQ(up.known_cells(), 8u) << "two cells of 4 on each axis cover 0..8";
  Vec3d end;
  EXPECT_TRUE(up.end_from({7.9, 0.1, 4.0}, end));
  EXPECT_TRUE(end == (Vec3d{4, 4, 4}));
  EXPECT_FALSE(up.end_from({-0.1, 1, 1}, end));
  EXPECT_FALSE(up.end_from({8.0, 1, 1}, end)) << "the far face belongs to no cell of its own";
}

TEST(Extraction, MergedTrajectoriesGiveTheCosineBoxesExactly) {
  // The DE boundaries are planes between grid points: every cell they cut has corners on both
  // sides, so merging must not move a single label, and it must save most of the steps.
  for (const bool periodic : {true, false}) {
    ScalarField f = cosine_field(32);
    f.periodic = periodic;
    ExtractionSettings full, merged;
    full.merge_levels = 1;
    merged.merge_levels = 3;
    const ExtractionResult a = extract_dissipation_elements(f, full), b = extract_dissipation_elements(f, merged);
    EXPECT_EQ(a.merged, 0u);
    EXPECT_GT(b.merged, f.size());
    EXPECT_LT(b.steps, a.steps / 3);
    ASSERT_EQ(b.elements.size(), 8u);
    for (const DissipationElement& e : b.elements) EXPECT_EQ(e.grid_points, 4096u);
    const ExtractionDifference d = compare_extractions(f, b, a);
    EXPECT_EQ(d.grid_points_changed, 0u);
    EXPECT_EQ(d.elements_only_in_a + d.elements_only_in_b, 0u);
  }
}

TEST(Extraction, MergedTrajectoriesAgreeWithTheFullTraceOnARandomField) {
  // On a 128³ random field the default merging (two levels) changes 0.01% of the labels and
  // loses no DE (tests/bench/extract_bench.py --compare-full). Here a 32³ field of about the
  // same scale in cells: over seeds 1..200 the median changes no label, 10 seeds change over
  // 0.2% and the worst (78) 1.46% (a DE boundary curved on the cell's scale, known_end_cells.h),
  // a DE of the full trace missing is at most 4 grid points, one only merging has at most 26.
  // The bounds sit well above those. The full trace is the reference.
  const ScalarField f = gaussian_random_field({32, 0.2, 1.0, test_seed()});
  ExtractionSettings full;
  full.merge_levels = 1;
  const ExtractionResult a = extract_dissipation_elements(f, full), b = extract_dissipation_elements(f, {});
  EXPECT_LT(b.steps, a.steps / 2);
  const ExtractionDifference d = compare_extractions(f, b, a);
  EXPECT_LT(double(d.grid_points_changed), 0.02 * double(f.size()));
  EXPECT_LT(double(d.largest_only_in_b), 0.0015 * double(f.size())) << "a DE of the full trace missing";
  EXPECT_LT(double(d.largest_only_in_a), 0.0015 * double(f.size())) << "a DE the full trace has not";
  EXPECT_EQ(b.unassigned, a.unassigned);
}

TEST(Extraction, MergedResultsDoNotDependOnThreadsOrRuns) {
  // Each level reads only the ends of coarser levels, complete before it starts.
  const ScalarField f = gaussian_random_field({24, 0.3, 1.0, test_seed()});
  for (const int levels : {2, 4}) {
    ExtractionSettings one, all;
    one.threads = 1;
    one.merge_levels = all.merge_levels = levels;
    const ExtractionResult a = extract_dissipation_elements(f, one), b = extract_dissipation_elements(f, all),
                           c = extract_dissipation_elements(f, all);
    EXPECT_GT(a.merged, 0u);
    EXPECT_EQ(a.labels, b.labels);
    EXPECT_EQ(b.labels, c.labels);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.merged, c.merged);
    ASSERT_EQ(a.extrema.size(), b.extrema.size());
    for (std::size_t i = 0; i < a.extrema.size(); ++i) EXPECT_TRUE(a.extrema[i].position == b.extrema[i].position);
  }
}

}  // namespace
}  // namespace de
