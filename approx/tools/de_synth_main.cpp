// de-synth: synthetic scalar fields (approx/field/synthetic_fields.h).
//
//   de-synth grf --n 128 [--eta E] [--k0 K] [--seed S] -o field.h5
//   de-synth cosine --n 64 [--a 1 --b 1 --c 1] [--scale sx,sy,sz] -o field.h5
// The output format follows the extension: .h5/.hdf5 is HDF5 (dataset "phi"); anything else is
// raw binary with a JSON sidecar (--dtype float32|float64).
#include <iostream>

#include "core/tools/cli_main.h"
#include "approx/field/field_io.h"
#include "approx/field/field_statistics.h"
#include "approx/field/synthetic_fields.h"

using namespace de;

int main(int argc, char** argv) {
  CLI::App app{"Synthetic scalar fields for DE extraction", "de-synth"};
  app.require_subcommand(1);
  std::string out, dtype = "float64";
  GrfParameters grf;
  int cos_n = 64;
  double a = 1, b = 1, c = 1;
  std::vector<double> scale = {1, 1, 1};
  auto* g = app.add_subcommand("grf", "Gaussian random field, spectrum (k/k0)^4 (1+(k/k0)^2)^(-17/6) exp(-5.2 k eta)");
  g->add_option("--n", grf.n, "grid points per side")->check(CLI::Range(4, 1024));
  g->add_option("--k0", grf.k0, "spectral peak scale, radians per cell")->check(CLI::PositiveNumber);
  g->add_option("--eta", grf.eta, "dissipation length, cells")->check(CLI::NonNegativeNumber);
  g->add_option("--seed", grf.seed, "random seed");
  g->add_option("-o,--output", out, "output field (.h5, or raw with a .json sidecar)")->required();
  g->add_option("--dtype", dtype, "raw output: float32 or float64")->check(CLI::IsMember({"float32", "float64"}));
  auto* cs = app.add_subcommand("cosine", "phi = a cos x + b cos y + c cos z at cell centres; DEs are boxes");
  cs->add_option("--n", cos_n, "grid points per side")->check(CLI::Range(2, 2048));
  cs->add_option("--a", a, "amplitude along x");
  cs->add_option("--b", b, "amplitude along y");
  cs->add_option("--c", c, "amplitude along z");
  cs->add_option("--scale", scale, "stretch of the box per axis: sx,sy,sz")->delimiter(',')->expected(3)->check(CLI::PositiveNumber);
  cs->add_option("-o,--output", out, "output field (.h5, or raw with a .json sidecar)")->required();
  cs->add_option("--dtype", dtype, "raw output: float32 or float64")->check(CLI::IsMember({"float32", "float64"}));
  return run_cli(app, argc, argv, "de-synth grf|cosine [options] -o OUT", [&] {
    const ScalarField f = g->parsed() ? gaussian_random_field(grf) : cosine_field(cos_n, a, b, c, {scale[0], scale[1], scale[2]});
    write_field(out, f, dtype == "float32" ? RawType::float32 : RawType::float64);
    std::cout << out << ": " << f.dims[0] << "x" << f.dims[1] << "x" << f.dims[2] << ", Taylor scale "
              << taylor_scale_cells(f) << " cells\n";
    return 0;
  });
}
