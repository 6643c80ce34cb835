// How de-extract and de-approx end under mpirun or srun (run inside run_cli's body). A failure
// every rank agreed on (RankError: bad input one rank found, Communicator::agree) is reported
// once, by rank 0, and every rank exits 1; a wrong argument likewise, exiting 2. Any other
// failure is one rank's alone while the others may be waiting for it: it is reported with the
// rank's number and ends every rank at once (MPI_Abort), so none hangs.
#pragma once

#include <CLI/CLI.hpp>
#include <iostream>

#include "approx/comm/communicator.h"

namespace de {

template <class Body>
int run_on_ranks(const Communicator& comm, const std::string& name, Body&& body) {
  try {
    return body();
  } catch (const RankError& e) {
    if (comm.rank() == 0) std::cerr << name << ": " << e.what() << "\n";
    return 1;
  } catch (const CLI::ParseError&) {
    if (comm.rank() == 0) throw;  // run_cli prints it with the usage line
    return 2;
  } catch (const std::exception& e) {
    if (comm.size() == 1) throw;
    std::cerr << name << ": rank " << comm.rank() << ": " << e.what() << "\n" << std::flush;
    comm.abort(1);
  }
}

}  // namespace de
