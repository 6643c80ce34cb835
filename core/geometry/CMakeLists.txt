# de_geometry: the data model (elements, samples, their statistics), the .dee format and file,
# tubelets, the cubic solvers and the ray-tubelet intersector. May depend on: de_util, zlib,
# Highway (the chain reject's vectors).
find_package(ZLIB REQUIRED)
find_package(hwy REQUIRED)
de_library(de_geometry
  SOURCES element.cpp element_stats.cpp dee_file.cpp tubelet.cpp spatial_region.cpp chain_reject.cpp
  USES de_util
  PRIVATE ZLIB::ZLIB hwy::hwy)
