include(GoogleTest)

add_executable(de_unit_tests
  cubic_solver_test.cpp
  dee_file_test.cpp
  tubelet_test.cpp
  tubelet_intersect_test.cpp
  stability_test.cpp
  test_scenes_test.cpp
)
find_package(ZLIB REQUIRED)
target_link_libraries(de_unit_tests PRIVATE de_stability ZLIB::ZLIB GTest::gtest_main)
gtest_discover_tests(de_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
