include(GoogleTest)

add_executable(de_unit_tests
  cubic_solver_test.cpp
  dee_file_test.cpp
  tubelet_test.cpp
  tubelet_intersect_test.cpp
  stability_test.cpp
  test_scenes_test.cpp
  camera_test.cpp
  image_io_test.cpp
  renderer_test.cpp
  tubelet_geometry_test.cpp
  field_io_test.cpp
  synthetic_fields_test.cpp
  extraction_test.cpp
  approximation_test.cpp
  request_parsing_test.cpp
  render_scheduler_test.cpp
  scene_cache_test.cpp
  access_token_test.cpp
)
find_package(ZLIB REQUIRED)
target_link_libraries(de_unit_tests PRIVATE de_stability de_render de_approx de_server ZLIB::ZLIB PkgConfig::OIIO GTest::gtest_main)
# Reference images live in the source tree (tests/unit/reference).
target_compile_definitions(de_unit_tests PRIVATE DE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(de_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
