# de_field: scalar fields on grids, their files (raw + JSON, HDF5), synthetic fields and field
# statistics. May depend on: de_util, HDF5, FFTW, nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET GLOBAL hdf5)
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET GLOBAL fftw3)
de_library(de_field
  SOURCES scalar_field.cpp hdf5_file.cpp field_io.cpp synthetic_fields.cpp field_statistics.cpp
  USES de_util
  PUBLIC PkgConfig::HDF5
  PRIVATE PkgConfig::FFTW nlohmann_json::nlohmann_json)
