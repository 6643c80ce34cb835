#include "approx/extract/rank_field.h"

#include "approx/field/field_io.h"

namespace de {

std::unique_ptr<GradientField> rank_gradient(const Communicator& comm, FieldBlock phi, const SlabDecomposition& slabs) {
  const PlaneRun want = slabs.field_planes(comm.rank());
  std::string failure;
  if (phi.first != want.first || phi.planes != want.count)
    failure = "holds planes " + std::to_string(phi.first) + " .. " + std::to_string(phi.first + phi.planes - 1) + ", not " +
              std::to_string(want.first) + " .. " + std::to_string(want.first + want.count - 1);
  else if (std::string bad = check_block(phi); !bad.empty()) failure = "scalar field: " + bad;
  comm.agree(failure);
  const PlaneRun g = slabs.gradient_planes(comm.rank());
  return std::make_unique<GradientField>(std::move(phi), g.first, g.count);
}

std::unique_ptr<GradientField> read_rank_gradient(const Communicator& comm, const std::string& path, const std::string& dataset,
                                                  const SlabDecomposition& slabs) {
  const PlaneRun want = slabs.field_planes(comm.rank());
  FieldBlock phi;
  std::string failure;
  try {
    phi = read_field_block(path, dataset, want.first, want.count);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  comm.agree(failure);
  return rank_gradient(comm, std::move(phi), slabs);
}

}  // namespace de
