// DE extraction on fields with known answers: the cosine field's DEs are exactly the boxes
// between the planes x, y, z ∈ {0, π} (8 per period, linear length π√3), and a scaled cosine
// field gives scaled boxes. Also: stored trajectories, the crossing filter, determinism, and
// the trajectory file.
#include "approx/extract/de_extraction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "approx/field/field_io.h"
#include "approx/field/synthetic_fields.h"
#include "approx/extract/trajectory_file.h"
#include "approx/extract/trajectory_store.h"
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

}  // namespace
}  // namespace de
