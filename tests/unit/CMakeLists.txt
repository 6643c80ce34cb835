# Unit tests, one subfolder per library (core/geometry/ tests de_geometry, and so on), in one
# GoogleTest executable that ctest runs test by test. Each area's CMakeLists.txt adds its tests;
# support/ holds what several tests share.
include(GoogleTest)
find_package(ZLIB REQUIRED)

add_executable(de_unit_tests)
add_subdirectory(core)
add_subdirectory(approx)
add_subdirectory(protocol)
add_subdirectory(server)
target_link_libraries(de_unit_tests PRIVATE de_stability de_joint_rays de_render de_demo de_export de_fit de_server_transport
                      ZLIB::ZLIB PkgConfig::OIIO GTest::gtest_main)
# Reference images live in the source tree (tests/unit/reference).
target_compile_definitions(de_unit_tests PRIVATE DE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(de_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
