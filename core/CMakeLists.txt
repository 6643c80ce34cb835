# core: the geometry of compact DE approximations (data model, .dee file, tubelets, ray
# intersection, built-in scenes) in de_core, which approx/ uses too; and the renderer (Embree
# scenes, shading, images) in de_render.
find_package(ZLIB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
# OpenImageIO through pkg-config: Debian's CMake export of it references tools and Python
# bindings that its -dev package does not install.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO)
find_package(libjpeg-turbo REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

add_library(de_core
  atomic_file.cpp
  element.cpp
  dee_file.cpp
  tubelet.cpp
  test_scenes.cpp
)
target_include_directories(de_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(de_core PRIVATE ZLIB::ZLIB)

add_library(de_render
  embree_device.cpp
  tubelet_geometry.cpp
  round_curve_geometry.cpp
  render_scene.cpp
  camera.cpp
  renderer.cpp
  image_io.cpp
)
target_link_libraries(de_render PUBLIC de_core embree TBB::tbb PRIVATE PkgConfig::OIIO libjpeg-turbo::turbojpeg)

add_executable(de-scene de_scene_main.cpp)
target_link_libraries(de-scene PRIVATE de_core)

add_executable(de-render de_render_main.cpp)
target_link_libraries(de-render PRIVATE de_render nlohmann_json::nlohmann_json CLI11::CLI11)
