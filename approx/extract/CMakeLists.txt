# de_extract: the gradient field, gradient trajectories, DE extraction and its statistics, and
# trajectory files.
# May depend on: de_field, de_comm, de_util, TBB.
find_package(TBB REQUIRED)
de_library(de_extract
  SOURCES gradient_field.cpp gradient_trajectory.cpp known_end_cells.cpp extremum_registry.cpp de_extraction.cpp extraction_statistics.cpp trajectory_file.cpp
          trajectory_store.cpp slab_decomposition.cpp level_tracing.cpp seed_extrema.cpp rank_field.cpp trajectory_handoff.cpp
  USES de_field de_comm
  PUBLIC TBB::tbb)
