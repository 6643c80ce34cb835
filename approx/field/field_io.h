// Scalar-field files (protocol/trajectory-format.md, "Scalar fields"): raw binary with a JSON sidecar, and
// HDF5. Readers validate everything (sizes against dims, NaN/Inf, absurd dims) and name the file
// and field in their errors; writers write to a temporary name and rename.
#pragma once

#include <stdexcept>
#include <string>

#include "approx/field/field_block.h"
#include "approx/field/scalar_field.h"

namespace de {

class FieldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class RawType { float32, float64 };
enum class RawOrder { c, fortran };  // C: the last of (x, y, z) varies fastest; Fortran: x fastest

// By extension: .h5/.hdf5 is HDF5 (dataset `dataset`; when empty, "phi" if the file has it, else
// its only 3-D dataset), anything else is raw with a sidecar PATH.json.
ScalarField read_field(const std::string& path, const std::string& dataset = "");
// What read_field would read, without its values (checked as far as that goes).
GridShape read_field_shape(const std::string& path, const std::string& dataset = "");
// Planes first .. first + planes − 1 of the field (wrapped on a periodic grid): what one rank of
// a distributed extraction reads, a hyperslab of the HDF5 dataset (a run of planes of a raw
// file), and nothing else. Its values are checked as read_field checks them.
FieldBlock read_field_block(const std::string& path, const std::string& dataset, int first, int planes);

// .h5 and .hdf5 (any case) are HDF5; everything else is raw with a sidecar.
bool is_hdf5_path(const std::string& path);
// By extension, as read_field reads it (raw: of `type`, Fortran order).
void write_field(const std::string& path, const ScalarField& f, RawType type = RawType::float64);

void write_field_h5(const std::string& path, const ScalarField& f, const std::string& dataset = "phi");
void write_field_raw(const std::string& path, const ScalarField& f, RawType type = RawType::float64,
                     RawOrder order = RawOrder::fortran);

}  // namespace de
