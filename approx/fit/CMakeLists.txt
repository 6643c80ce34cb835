# de_fit: the paper's centre-line and cross-section approximation of each DE and its error
# metrics. May depend on: de_extract, de_field, de_geometry, de_util.
de_library(de_fit
  SOURCES de_approximation.cpp approximation_metrics.cpp
  USES de_extract de_geometry)
