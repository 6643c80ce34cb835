# approx: scalar fields, synthetic turbulence, DE extraction by gradient trajectories, and
# trajectory files (the approximation itself follows in its own issue).
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET GLOBAL hdf5)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3)

add_library(de_approx
  scalar_field.cpp
  hdf5_file.cpp
  field_io.cpp
  synthetic_fields.cpp
  gradient_field.cpp
  gradient_trajectory.cpp
  de_extraction.cpp
  de_approximation.cpp
  approximation_metrics.cpp
  trajectory_file.cpp
  trajectory_store.cpp
)
target_link_libraries(de_approx PUBLIC de_core PkgConfig::HDF5 TBB::tbb PRIVATE PkgConfig::FFTW nlohmann_json::nlohmann_json)

find_package(CLI11 REQUIRED)
add_executable(de-synth de_synth_main.cpp)
target_link_libraries(de-synth PRIVATE de_approx CLI11::CLI11)
add_executable(de-extract de_extract_main.cpp)
target_link_libraries(de-extract PRIVATE de_approx CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(de-approx de_approx_main.cpp)
target_link_libraries(de-approx PRIVATE de_approx CLI11::CLI11 nlohmann_json::nlohmann_json)
