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

}  // namespace de
