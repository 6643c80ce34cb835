# Tests of core's libraries: de_util, de_geometry, de_demo, de_export, de_render.
target_sources(de_unit_tests PRIVATE
  util/random_test.cpp
  util/quantile_test.cpp
  util/sym2_test.cpp
  util/atomic_file_test.cpp
  geometry/element_stats_test.cpp
  geometry/cubic_solver_test.cpp
  geometry/dee_file_test.cpp
  geometry/tubelet_test.cpp
  geometry/tubelet_intersect_test.cpp
  geometry/chain_reject_test.cpp
  geometry/stability_test.cpp
  geometry/spatial_region_test.cpp
  demo/demo_scenes_test.cpp
  export/vtk_polydata_test.cpp
  render/camera_test.cpp
  render/framebuffer_test.cpp
  render/image_format_test.cpp
  render/element_colors_test.cpp
  render/pick_test.cpp
  render/image_io_test.cpp
  render/renderer_test.cpp
  render/denormal_mode_test.cpp
  render/tubelet_geometry_test.cpp
  render/far_origin_test.cpp
  render/joints_test.cpp
)
