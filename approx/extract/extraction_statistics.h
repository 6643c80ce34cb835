// The figures of an extraction that DE studies quote first: how many DEs, maxima and minima, how
// many grid points no trajectory assigned, and the DEs' linear lengths in units of the field's
// Taylor scale (Wang and Peters find a mean near 1 to 2 Taylor scales in turbulence).
#pragma once

#include <cstddef>
#include <cstdint>

#include "approx/extract/de_extraction.h"

namespace de {

struct ExtractionStatistics {
  std::size_t elements = 0, maxima = 0, minima = 0;
  std::uint64_t unassigned_grid_points = 0;
  double taylor_scale_cells = 0;
  double linear_length_mean_taylor = 0, linear_length_std_taylor = 0;  // population mean and deviation
};

ExtractionStatistics extraction_statistics(const ScalarField& f, const ExtractionResult& r);
// The same with the field's Taylor scale already known (a distributed run's, rank_field.h).
ExtractionStatistics extraction_statistics(const GridShape& f, const ExtractionResult& r, double taylor_scale_cells);

// How two extractions of one field differ (say, with and without trajectory merging): a grid
// point keeps its DE when both give it a DE between the same two extrema (of the same kind and
// within half a cell, minimal image on a periodic grid) with the same periods, or both none.
// An element of one is in the other when the other has an element like that.
struct ExtractionDifference {
  std::uint64_t grid_points_changed = 0;
  std::size_t elements_only_in_a = 0, elements_only_in_b = 0;
  std::uint64_t largest_only_in_a = 0, largest_only_in_b = 0;  // grid points of the largest such element
};
ExtractionDifference compare_extractions(const ScalarField& f, const ExtractionResult& a, const ExtractionResult& b);

}  // namespace de
