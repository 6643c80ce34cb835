# Tests of core's libraries: de_geometry, de_demo, de_render.
target_sources(de_unit_tests PRIVATE
  geometry/cubic_solver_test.cpp
  geometry/dee_file_test.cpp
  geometry/tubelet_test.cpp
  geometry/tubelet_intersect_test.cpp
  geometry/stability_test.cpp
  demo/demo_scenes_test.cpp
  render/camera_test.cpp
  render/image_io_test.cpp
  render/renderer_test.cpp
  render/tubelet_geometry_test.cpp
)
