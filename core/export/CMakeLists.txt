# de_export: elements as VTK data sets (centre lines and tubelet surfaces) and the .vtp file
# that holds them, for ParaView and the like. May depend on: de_geometry, de_util.
de_library(de_export
  SOURCES vtk_polydata.cpp element_export.cpp
  USES de_geometry)
