# core: the geometry of compact DE approximations (data model, .dee file, tubelets, ray
# intersection) and the built-in test scenes.
find_package(ZLIB REQUIRED)

add_library(de_core
  element.cpp
  dee_file.cpp
  tubelet.cpp
  test_scenes.cpp
)
target_include_directories(de_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(de_core PRIVATE ZLIB::ZLIB)

add_executable(de-scene de_scene_main.cpp)
target_link_libraries(de-scene PRIVATE de_core)
