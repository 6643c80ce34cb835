# de_comm: the ranks of a distributed run and what they say to each other (MPI underneath; one
# rank without a launcher). May depend on: OpenMPI (its C API, kept out of the header; the one
# parallel HDF5 is built with).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MPI REQUIRED IMPORTED_TARGET GLOBAL ompi-c)
de_library(de_comm
  SOURCES communicator.cpp
  PRIVATE PkgConfig::MPI)
# The C API only: OpenMPI's deprecated C++ bindings would otherwise come along with mpi.h.
target_compile_definitions(de_comm PRIVATE OMPI_SKIP_MPICXX=1)
